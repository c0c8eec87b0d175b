# One executable per *_test.cpp, so a broken test file never hides the others.
include(GoogleTest)
file(GLOB_RECURSE POLYGMAP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${POLYGMAP_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${src})
  get_filename_component(area ${rel} DIRECTORY)
  # Simulator tests are only built with the simulator.
  if(area MATCHES "^sim" AND NOT POLYGMAP_BUILD_SIM)
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE polygmap_core polygmap_io GTest::gtest_main GTest::gmock)
  if(POLYGMAP_BUILD_SIM)
    target_link_libraries(${name} PRIVATE polygmap_sim)
  endif()
  target_compile_definitions(${name} PRIVATE
    POLYGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    POLYGMAP_BINARY="$<TARGET_FILE:polygmap>"
    POLYGMAP_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  add_dependencies(${name} polygmap)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${area})
endforeach()
