#pragma once
// What the benchmarks print about the machine they ran on, and their number format.

#include <string>

namespace hemiface::bench {

// The CPU's model name from /proc/cpuinfo, or "unknown".
std::string CpuModel();
// The CPUs this process may run on, as `nproc` counts them (-1 if unknown).
int UsableCpus();
// `value` with `decimals` digits after the point.
std::string Fixed(double value, int decimals);

}  // namespace hemiface::bench
