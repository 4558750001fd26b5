#include "core/util/Version.hpp"

namespace riser {

const char* programVersion() { return RISER_VERSION; }

}  // namespace riser
