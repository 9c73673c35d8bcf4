// Compiled with -ffast-math by the ctest runtime_rejects_fast_math, which expects the runtime's
// #error (box_qp_types.hpp): fast-math lets the compiler delete the NaN/Inf guards.
#include "holdfast/runtime/mpc_step.hpp"

int main() { return 0; }
