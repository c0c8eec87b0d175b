#include "polygmap/core/surface.hpp"

namespace polygmap {

const char* toString(SurfaceMaterial m) {
  switch (m) {
    case SurfaceMaterial::Matte: return "matte";
    case SurfaceMaterial::Dark: return "dark";
    case SurfaceMaterial::Glossy: return "glossy";
  }
  return "matte";
}

bool parseSurfaceMaterial(const std::string& s, SurfaceMaterial& out) {
  if (s == "matte") out = SurfaceMaterial::Matte;
  else if (s == "dark") out = SurfaceMaterial::Dark;
  else if (s == "glossy") out = SurfaceMaterial::Glossy;
  else return false;
  return true;
}

}  // namespace polygmap
