#pragma once
// Force-included into the no-allocation test (holdfast_no_allocation_tests, tests/runtime/CMakeLists.txt) before
// Eigen: Eigen's stack scratch buffers (EIGEN_ALLOCA, used for temporaries of dynamic size) are
// counted too, so the no-allocation test also catches temporaries that would become heap
// allocations on a target without alloca. Counted in no_allocation_test.cpp.
void HoldfastCountEigenAlloca() noexcept;
#define EIGEN_ALLOCA(size) (HoldfastCountEigenAlloca(), __builtin_alloca(size))
