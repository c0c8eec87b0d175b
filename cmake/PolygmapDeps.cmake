# Finds the Debian 12 packages polygmap builds against (scripts/install-deps.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Debian's split OpenCV packages (libopencv-core-dev, ...) ship neither a CMake config nor a
# .pc file, so the three modules used are found directly.
find_path(POLYGMAP_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs)
  find_library(POLYGMAP_OPENCV_${module} opencv_${module} REQUIRED)
  add_library(polygmap::opencv_${module} UNKNOWN IMPORTED)
  set_target_properties(polygmap::opencv_${module} PROPERTIES
    IMPORTED_LOCATION ${POLYGMAP_OPENCV_${module}}
    INTERFACE_INCLUDE_DIRECTORIES ${POLYGMAP_OPENCV_INCLUDE})
endforeach()

# Clipper 1 (libpolyclipping-dev): its .pc has an empty Version, so find it directly.
find_path(POLYGMAP_CLIPPER_INCLUDE polyclipping/clipper.hpp REQUIRED)
find_library(POLYGMAP_CLIPPER_LIB polyclipping REQUIRED)
add_library(polygmap::polyclipping UNKNOWN IMPORTED)
set_target_properties(polygmap::polyclipping PROPERTIES
  IMPORTED_LOCATION ${POLYGMAP_CLIPPER_LIB}
  INTERFACE_INCLUDE_DIRECTORIES ${POLYGMAP_CLIPPER_INCLUDE})

if(POLYGMAP_BUILD_SIM)
  find_package(mujoco REQUIRED)
  # Exactly one GL platform library: EGL (surfaceless Mesa). See DEPENDENCIES.md.
  find_package(OpenGL REQUIRED COMPONENTS EGL)
endif()

if(POLYGMAP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(POLYGMAP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
