// angles.hpp is header-only; this unit keeps the library's source list honest about it.
#include "core/angles.hpp"
