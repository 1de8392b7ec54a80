# web/: the dashboard, embedded into tapsim-server (web/web_assets.h).
# uPlot comes from web/node_modules, which scripts/vendor-web fills (npm ci,
# pinned by web/package-lock.json); the build itself downloads nothing.
include(EmbedFiles)

set(TAPSIM_UPLOT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/uplot)
if(NOT EXISTS ${TAPSIM_UPLOT_DIR}/dist/uPlot.iife.min.js OR
   NOT EXISTS ${TAPSIM_UPLOT_DIR}/dist/uPlot.min.css)
  message(FATAL_ERROR
    "web/node_modules/uplot is missing: the dashboard embeds uPlot from there.\n"
    "Run scripts/vendor-web (npm ci --prefix web; scripts/install-deps runs it too), "
    "then configure again.")
endif()

tapsim_embed_files(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
  HEADER web/web_assets.h
  NAMESPACE tapsim::web
  FILES
    index.html ${CMAKE_CURRENT_SOURCE_DIR}/index.html
    common.js ${CMAKE_CURRENT_SOURCE_DIR}/common.js
    plot.js ${CMAKE_CURRENT_SOURCE_DIR}/plot.js
    packing.js ${CMAKE_CURRENT_SOURCE_DIR}/packing.js
    paper_panel.js ${CMAKE_CURRENT_SOURCE_DIR}/paper_panel.js
    runs_page.js ${CMAKE_CURRENT_SOURCE_DIR}/runs_page.js
    run_page.js ${CMAKE_CURRENT_SOURCE_DIR}/run_page.js
    app.js ${CMAKE_CURRENT_SOURCE_DIR}/app.js
    style.css ${CMAKE_CURRENT_SOURCE_DIR}/style.css
    # The paper's values: the one copy, report/paper_values.json (issue 20).
    paper_values.json ${PROJECT_SOURCE_DIR}/report/paper_values.json
    uPlot.iife.min.js ${TAPSIM_UPLOT_DIR}/dist/uPlot.iife.min.js
    uPlot.min.css ${TAPSIM_UPLOT_DIR}/dist/uPlot.min.css
    uPlot.LICENSE.txt ${TAPSIM_UPLOT_DIR}/LICENSE)

tapsim_cc_library(NAME tapsim_web
  SRCS ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
  HDRS web_assets.h)

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_web_test SRCS web_assets_test.cc DEPS tapsim_web)
endif()
