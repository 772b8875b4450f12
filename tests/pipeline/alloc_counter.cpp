// The one translation unit of test_pipeline that replaces global operator new (allocation_count() counts).
#include "common/counting_new.hpp"
