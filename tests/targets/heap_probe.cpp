// Negative test of the symbol check (targets.py symbols): this object calls operator new[] /
// delete[] and the C++ runtime's exception path (std::array::at), so the check must flag it.
// Compiled with the target's flags, never linked.
#include <array>
#include <new>

int* ProbeHeap(int n) { return new int[static_cast<unsigned>(n)]; }
void ProbeFree(int* p) { delete[] p; }
int ProbeThrow(const std::array<int, 4>& a, unsigned i) { return a.at(i); }  // std::__throw_out_of_range_fmt
