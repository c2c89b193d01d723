// Where the tests' data files are (tests/data of the checkout the tests were built from).
#pragma once

namespace gearrattle::testing {

const char* TestDataDir();

}  // namespace gearrattle::testing
