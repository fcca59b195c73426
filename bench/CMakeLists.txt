# Google Benchmark kernels and whole-run timings (issue 4).
