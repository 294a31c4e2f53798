"""The Python examples' one figure each (matplotlib, optional): named curves on shared axes,
saved as a PNG. Not an example itself."""
import pathlib


def lines(out_dir, name, title, xlabel, ylabel, series):
    """Draw `series` ({label: (x, y)}) into out_dir/name; returns the path, or None without
    matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure")
        return None
    fig, ax = plt.subplots(figsize=(8, 5))
    for label, (x, y) in series.items():
        ax.plot(x, y, label=label)
    ax.set(title=title, xlabel=xlabel, ylabel=ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend()
    path = pathlib.Path(out_dir) / name
    fig.savefig(path, dpi=100)
    plt.close(fig)
    print(f"wrote {path}")
    return path
