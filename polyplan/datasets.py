"""PLACEHOLDER: replaced by the datasets helper."""
