#pragma once

#include <cstdint>

namespace amdtdc {

/// Heap allocations made so far by the calling thread. Defined only in executables that link
/// `amdtdc::alloc_counter` (which replaces the global operator new).
/// Services read it around their steady-state loop to prove it allocates nothing.
std::uint64_t ThreadHeapAllocations();

}  // namespace amdtdc
