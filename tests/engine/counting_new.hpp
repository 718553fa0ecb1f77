// The test program's global operator new counts every allocation (of the test, of libfusegraph
// and of the nodes it runs). Defined in counting_new.cc, a translation unit of its own, so that
// the compiler cannot inline the replaced delete next to a new it takes for the built-in one.
#pragma once

namespace fusegraph::test_support {
/// Allocations so far through any form of global operator new.
long allocation_count();
}  // namespace fusegraph::test_support
