# The run report page (issue 9): `npm ci` from the committed lock file, then esbuild bundles
# src/ (three.js, uPlot) into ONE self-contained HTML template, report_template.html, in this
# build folder. `polygmap report` / `climb --report` fill it with a run's data. Everything runs in
# the build tree (package files and sources are copied there), so the source tree stays clean.
# Without node and npm the bundle is skipped (every other target still builds) and `polygmap
# report` exits 2 saying the template is missing.
set(POLYGMAP_REPORT_TEMPLATE ${CMAKE_CURRENT_BINARY_DIR}/report_template.html)
target_compile_definitions(polygmap PRIVATE POLYGMAP_REPORT_TEMPLATE="${POLYGMAP_REPORT_TEMPLATE}")

find_program(POLYGMAP_NODE node)
find_program(POLYGMAP_NPM npm)
if(NOT EXISTS "${POLYGMAP_NODE}" OR NOT EXISTS "${POLYGMAP_NPM}")
  message(STATUS "polygmap: node or npm not found: the web report bundle (report_bundle) is skipped; "
                 "`polygmap report` and `climb --report` will refuse with exit code 2")
  return()
endif()
message(STATUS "polygmap: web report bundled with ${POLYGMAP_NODE} and ${POLYGMAP_NPM}")

set(work ${CMAKE_CURRENT_BINARY_DIR}/npm)
file(MAKE_DIRECTORY ${work})  # the custom commands run in it
file(GLOB POLYGMAP_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*)

# npm ci: exactly the versions of package-lock.json (--ignore-scripts: none is needed; esbuild's
# binary comes from its @esbuild/<platform> package).
add_custom_command(
  OUTPUT ${work}/npm-ci.stamp
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${work}/
  COMMAND ${POLYGMAP_NPM} ci --no-audit --no-fund --ignore-scripts --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${work}/npm-ci.stamp
  WORKING_DIRECTORY ${work}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  COMMENT "report: npm ci (three, uplot, esbuild, playwright-core)"
  VERBATIM)

add_custom_command(
  OUTPUT ${POLYGMAP_REPORT_TEMPLATE}
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/src ${work}/src
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${work}/
  COMMAND ${POLYGMAP_NODE} ${work}/build.mjs ${POLYGMAP_REPORT_TEMPLATE}
  WORKING_DIRECTORY ${work}
  DEPENDS ${work}/npm-ci.stamp ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${POLYGMAP_REPORT_SOURCES}
  COMMENT "report: bundling the page template"
  VERBATIM)

add_custom_target(report_bundle ALL DEPENDS ${POLYGMAP_REPORT_TEMPLATE})
# For the browser test: node and playwright-core of this bundle's node_modules.
set(POLYGMAP_REPORT_NODE_MODULES ${work}/node_modules PARENT_SCOPE)
