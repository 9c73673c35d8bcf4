#pragma once
// Force-included into every runtime test translation unit (tests/runtime/CMakeLists.txt) before
// Eigen: Eigen's stack scratch buffers (EIGEN_ALLOCA, used for temporaries of dynamic size) are
// counted too, so the no-allocation test also catches temporaries that would become heap
// allocations on a target without alloca. Counted in no_allocation_test.cpp.
void HoldfastCountEigenAlloca() noexcept;
#define EIGEN_ALLOCA(size) (HoldfastCountEigenAlloca(), __builtin_alloca(size))
