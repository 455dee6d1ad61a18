# The run viewer's page (pointguard view): three.js and the page's script bundled by esbuild from
# the npm packages pinned in app/view/package-lock.json, then compiled into pointguard_app with
# the page template. Included from app/CMakeLists.txt, so CMAKE_CURRENT_* are app/'s.
# node and npm are Debian's (tools/debian-packages.txt); npm fetches only the locked packages.

find_program(POINTGUARD_NODE node)
find_program(POINTGUARD_NPM npm)
if(NOT POINTGUARD_NODE OR NOT POINTGUARD_NPM)
  message(FATAL_ERROR "pointguard view needs node and npm (Debian packages nodejs, npm): run tools/deps.sh")
endif()

set(POINTGUARD_VIEW_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/view)
set(POINTGUARD_VIEW_BINARY ${CMAKE_CURRENT_BINARY_DIR}/view)
set(POINTGUARD_VIEW_NODE_MODULES ${POINTGUARD_VIEW_BINARY}/node_modules CACHE INTERNAL "the viewer's npm packages")
file(MAKE_DIRECTORY ${POINTGUARD_VIEW_BINARY})

add_custom_command(
  OUTPUT ${POINTGUARD_VIEW_BINARY}/node_modules/.package-lock.json
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${POINTGUARD_VIEW_SOURCE}/package.json
          ${POINTGUARD_VIEW_SOURCE}/package-lock.json ${POINTGUARD_VIEW_BINARY}
  COMMAND ${POINTGUARD_NPM} ci --no-audit --no-fund --prefer-offline --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${POINTGUARD_VIEW_BINARY}/node_modules/.package-lock.json
  WORKING_DIRECTORY ${POINTGUARD_VIEW_BINARY}
  DEPENDS ${POINTGUARD_VIEW_SOURCE}/package.json ${POINTGUARD_VIEW_SOURCE}/package-lock.json
  COMMENT "npm ci: three.js and esbuild for the run viewer (app/view/package-lock.json)"
  VERBATIM)

file(GLOB POINTGUARD_VIEW_SCRIPTS CONFIGURE_DEPENDS ${POINTGUARD_VIEW_SOURCE}/src/*.js)
add_custom_command(
  OUTPUT ${POINTGUARD_VIEW_BINARY}/bundle.js
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${POINTGUARD_VIEW_BINARY}/node_modules
          ${POINTGUARD_VIEW_BINARY}/node_modules/.bin/esbuild
          ${POINTGUARD_VIEW_SOURCE}/src/main.js --bundle --minify --format=iife --target=es2020
          --outfile=${POINTGUARD_VIEW_BINARY}/bundle.js --log-level=warning
  DEPENDS ${POINTGUARD_VIEW_SCRIPTS} ${POINTGUARD_VIEW_BINARY}/node_modules/.package-lock.json
  COMMENT "esbuild: the run viewer's script with three.js"
  VERBATIM)

add_custom_command(
  OUTPUT ${POINTGUARD_VIEW_BINARY}/view_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DPAGE=${POINTGUARD_VIEW_SOURCE}/page.html -DBUNDLE=${POINTGUARD_VIEW_BINARY}/bundle.js
          -DOUT=${POINTGUARD_VIEW_BINARY}/view_assets.cpp -P ${POINTGUARD_VIEW_SOURCE}/embed.cmake
  DEPENDS ${POINTGUARD_VIEW_SOURCE}/page.html ${POINTGUARD_VIEW_BINARY}/bundle.js ${POINTGUARD_VIEW_SOURCE}/embed.cmake
  COMMENT "the run viewer's page and script, compiled in"
  VERBATIM)
add_custom_target(pointguard_view_assets DEPENDS ${POINTGUARD_VIEW_BINARY}/view_assets.cpp)

target_sources(pointguard_app PRIVATE ${POINTGUARD_VIEW_BINARY}/view_assets.cpp)
# Two string literals of the page's size, past the 64 KiB ISO C++ guarantees (GCC and Clang take them).
set_source_files_properties(${POINTGUARD_VIEW_BINARY}/view_assets.cpp PROPERTIES COMPILE_OPTIONS -Wno-overlength-strings)
add_dependencies(pointguard_app pointguard_view_assets)
