"""Repository-wide pytest set-up: figures are drawn off-screen in every test, doctest and notebook run."""

import matplotlib

matplotlib.use("Agg")
