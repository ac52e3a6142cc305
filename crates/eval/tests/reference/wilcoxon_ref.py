# Reference values for crates/eval/src/inference tests: scipy.stats.wilcoxon.
import numpy as np, scipy
from scipy import stats
print("scipy", scipy.__version__, "numpy", np.__version__)
darwin = [6, 8, 14, 16, 23, 24, 28, 29, 41, -48, 49, 56, 60, -67, 75]
def show(name, d, **kw):
    r = stats.wilcoxon(d, **kw)
    print(name, kw, "statistic=%r pvalue=%r" % (float(r.statistic), float(r.pvalue)), "z=%r" % (float(r.zstatistic),) if hasattr(r, "zstatistic") else "")
show("darwin", darwin, method="exact")
show("darwin", darwin, method="exact", alternative="greater")
show("darwin", darwin, method="asymptotic", correction=False)
show("darwin", darwin, method="asymptotic", correction=True)
rng = np.random.default_rng(20261217)
small = np.round(rng.normal(0.4, 1.0, 9), 3)
print("small", list(map(float, small)))
show("small", small, method="exact")
ties = np.round(rng.normal(0.3, 1.0, 12), 0)
print("ties", list(map(float, ties)))
show("ties", ties)   # auto: permutation (exact enumeration, n <= 13) because of ties/zeros
show("ties", ties, method="asymptotic", correction=True)
large = np.round(rng.normal(0.2, 1.0, 80), 1)
print("large", list(map(float, large)))
show("large", large, method="asymptotic", correction=False)
show("large", large, method="asymptotic", correction=True)
show("large", large)  # auto for n > 50: asymptotic, correction=False
