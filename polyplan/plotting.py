"""PLACEHOLDER: replaced by the plotting helper."""
def plot(*a, **k):
    raise NotImplementedError
