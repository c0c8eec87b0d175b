// This build's version (apps/commands.hpp): the header is generated at build time by
// cmake/PolygmapVersion.cmake.
#include "apps/commands.hpp"
#include "polygmap_version.hpp"

namespace polygmap::apps {

std::string polygmapVersion() { return POLYGMAP_VERSION; }

}  // namespace polygmap::apps
