// The one translation unit that knows where tests/data is. The path is absolute and
// differs from checkout to checkout (every CI run is a fresh clone at a new path): kept
// out of the test sources, it changes this file's compile command alone, so ccache can
// serve every test object of one checkout to the next.
#include "test_data_dir.h"

namespace gearrattle::testing {

const char* TestDataDir() { return GEARRATTLE_TEST_DATA_DIR; }

}  // namespace gearrattle::testing
