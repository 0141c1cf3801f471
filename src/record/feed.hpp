#pragma once

// feed_estimator is part of the run loop; this header is kept for the tests that feed one
// estimator by hand.
#include "record/run_loop.hpp"
