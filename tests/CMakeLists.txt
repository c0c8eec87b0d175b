# One executable per tests/<area>/*_test.cpp, so a broken test file never hides the others.
# A test links the library of its area (tests/perception -> polygmap_perception, tests/sim ->
# polygmap_sim, ...) plus core and io.
include(GoogleTest)
file(GLOB_RECURSE POLYGMAP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${POLYGMAP_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${src})
  get_filename_component(area ${rel} DIRECTORY)
  if(area MATCHES "^(sim|report)" AND NOT POLYGMAP_BUILD_SIM)
    continue()
  endif()
  if(area STREQUAL "report" AND NOT TARGET report_bundle)
    continue()  # no node/npm: no report page to test
  endif()
  if(area MATCHES "^ros" AND NOT POLYGMAP_HAVE_ROS)
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE polygmap_core polygmap_io GTest::gtest_main GTest::gmock)
  if(TARGET polygmap_${area})
    target_link_libraries(${name} PRIVATE polygmap_${area})
  endif()
  if(area STREQUAL "sim" AND name MATCHES "^estimation_" AND TARGET polygmap_estimation)
    target_link_libraries(${name} PRIVATE polygmap_estimation)  # sim-driven estimator accuracy tests
  endif()
  if(area STREQUAL "apps" OR area STREQUAL "pipeline")
    target_link_libraries(${name} PRIVATE ${POLYGMAP_STAGE_LIBS})
    if(POLYGMAP_BUILD_SIM)
      target_link_libraries(${name} PRIVATE polygmap_sim)
    endif()
  endif()
  target_compile_definitions(${name} PRIVATE
    POLYGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    POLYGMAP_BINARY="$<TARGET_FILE:polygmap>")
  if(area STREQUAL "apps" OR area STREQUAL "report")
    add_dependencies(${name} polygmap)
  endif()
  if(area STREQUAL "report" AND TARGET report_bundle)
    add_dependencies(${name} report_bundle)  # the page template and playwright-core
  endif()
  if(area STREQUAL "ros")
    add_dependencies(${name} polygmap polygmap_node polygmap_sim_bridge)  # the tests run them
    set_target_properties(${name} PROPERTIES CXX_STANDARD 17)  # ROS 1 message headers (cmake/PolygmapRos.cmake)
  endif()
  if(area STREQUAL "ros")
    # Alone: the integration test runs roscore, the bridge and the node in real time; sharing the
    # two cores with a climb and a browser test starved the node (82 of 91 frames in one CI run).
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${area} RUN_SERIAL TRUE)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${area})
  endif()
endforeach()

# The perception libFuzzer target (clang, ASan + UBSan), run briefly as a test: it compiles the
# perception and core sources once more with clang (about a minute of one core, plus the run);
# skipped (passes) where clang++ is absent. Off: -DPOLYGMAP_FUZZ=OFF.
option(POLYGMAP_FUZZ "Add ctest entries that build and run the perception and input fuzzers for POLYGMAP_FUZZ_SECONDS (need clang++)" ON)
set(POLYGMAP_FUZZ_SECONDS 20 CACHE STRING "Run time of each fuzzer test, s")
if(POLYGMAP_FUZZ)
  add_test(NAME perception_fuzz
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/perception/fuzz/run_fuzzer.sh ${CMAKE_BINARY_DIR}/fuzz ${POLYGMAP_FUZZ_SECONDS})
  set_tests_properties(perception_fuzz PROPERTIES LABELS "perception;fuzz" TIMEOUT 1800)
  # The input readers' fuzzer (tests/io/fuzz: YAML, camera.yaml, dataset files, map JSON, scenario
  # and MJCF scene, run folder JSON): its objects go through ccache, the seeds include a short
  # recording made with the built program (it reads MJCF through MuJoCo, so it needs the simulator).
  if(POLYGMAP_BUILD_SIM)
    add_test(NAME input_fuzz
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/io/fuzz/run_fuzzer.sh ${CMAKE_BINARY_DIR}/input_fuzz ${POLYGMAP_FUZZ_SECONDS} $<TARGET_FILE:polygmap>)
    set_tests_properties(input_fuzz PROPERTIES LABELS "io;fuzz" TIMEOUT 1800)
  endif()
endif()

# The suite as a Slurm array job on a real single-node cluster started on this machine (munge,
# slurmctld, slurmd from scripts/install-deps.sh), compared with a local suite of the same seed.
# Six kinematic cases run twice (cluster and local): about two minutes on two cores.
if(POLYGMAP_BUILD_SIM)
  add_test(NAME suite_on_slurm
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/suite_on_slurm_test.sh $<TARGET_FILE:polygmap> ${PROJECT_SOURCE_DIR})
  set_tests_properties(suite_on_slurm PROPERTIES LABELS "slurm;apps" TIMEOUT 1200)
endif()
# The documentation's relative links: every link in README.md and docs/*.md names an existing
# file (and heading); the self-test proves the check fails on broken links (tests/data/doc_links).
add_test(NAME doc_links COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-doc-links.sh ${PROJECT_SOURCE_DIR})
add_test(NAME doc_links_self_test COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-doc-links.sh --self-test)
set_tests_properties(doc_links doc_links_self_test PROPERTIES LABELS docs)
