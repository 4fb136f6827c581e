// Counts every heap allocation of the test process: allocation_counter.cpp interposes malloc,
// calloc, realloc and the aligned variants (operator new, Eigen's aligned_malloc and every
// library end up there) and forwards to glibc. Link that file into a test binary to use it.
#pragma once

namespace adr_imitation::testing {

/// Allocations so far in the whole process (all threads).
long allocation_count();

/// Sets the counter, e.g. back to an earlier value to leave a block out of a measurement.
void set_allocation_count(long value);

}  // namespace adr_imitation::testing
