"""Layer 1, numerics: the arithmetic the metrics rely on for their bits (a correctly rounded
libm, a fixed-order symmetric eigensolver, sparse solves, R's quantiles and spline). It
imports only the bottom layer (`dnekit.errors`, `dnekit.presets`, `dnekit.kernels`)."""
