#pragma once
// GoogleTest's header for the emulated target: the test sources of tests/unit include
// <gtest/gtest.h>; on the target this directory comes first on the include path and the macros
// come from minitest (tests/target/minitest.hpp). Host builds never see this file.
#include "tests/target/minitest.hpp"
