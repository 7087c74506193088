"""One BLAS thread for the command-line front ends (imported by them before numpy).

numpy's OpenBLAS starts a thread per core when it is imported. mgfe's matrices are 3x3 and
4x4, far below any size a second thread helps, so on a 2-core machine those threads only cost
about 0.1 s of CPU per process, a third of a small scene's cold lint. A value the user set is
kept. The library (`mgfe_lsp.api`) leaves the host process's setting alone.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
