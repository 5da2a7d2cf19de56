# The job daemon and its HTTP clients: `pdsfem serve|submit|status|results|cancel`. One folder a
# role: store/ (SQLite, campaigns, jobs), http/ (the API and its server), executors/ (where runs
# run), client/ (the commands that talk to a daemon).
# The dashboard (service/web/) and Debian's Chart.js, compiled into the daemon: it serves them
# without reading or downloading anything at run time.
set(PDSFEM_CHART_JS /usr/share/javascript/chart.js/chart.min.js CACHE FILEPATH
    "Chart.js 3 (UMD build) from Debian's libjs-chart.js, embedded in the dashboard")
if(NOT EXISTS ${PDSFEM_CHART_JS})
  message(FATAL_ERROR "The dashboard needs Chart.js at ${PDSFEM_CHART_JS}: apt-get install libjs-chart.js "
                      "(scripts/setup.sh does), or set PDSFEM_CHART_JS")
endif()
file(GLOB_RECURSE pdsfem_web_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/web
     ${CMAKE_CURRENT_SOURCE_DIR}/web/*)
list(SORT pdsfem_web_files)
set(pdsfem_web_manifest "")
set(pdsfem_web_depends ${PDSFEM_CHART_JS})
foreach(f IN LISTS pdsfem_web_files)
  get_filename_component(ext ${f} LAST_EXT)
  if(ext STREQUAL ".html")
    set(type "text/html")
  elseif(ext STREQUAL ".js")
    set(type "text/javascript")
  elseif(ext STREQUAL ".css")
    set(type "text/css")
  elseif(ext STREQUAL ".json")
    set(type "application/json")
  elseif(ext STREQUAL ".svg")
    set(type "image/svg+xml")
  else()
    message(FATAL_ERROR "service/web/${f}: no content type for '${ext}' files (add one in service/CMakeLists.txt)")
  endif()
  set(url "/assets/${f}")
  if(f STREQUAL "index.html")
    set(url "/")
  endif()
  string(APPEND pdsfem_web_manifest "${url}|${type}|${CMAKE_CURRENT_SOURCE_DIR}/web/${f}\n")
  list(APPEND pdsfem_web_depends ${CMAKE_CURRENT_SOURCE_DIR}/web/${f})
endforeach()
string(APPEND pdsfem_web_manifest "/assets/vendor/chart.min.js|text/javascript|${PDSFEM_CHART_JS}\n")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_manifest.txt CONTENT "${pdsfem_web_manifest}")
set(PDSFEM_WEB_ASSETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/web_assets_data.cpp)
add_custom_command(
  OUTPUT ${PDSFEM_WEB_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${PDSFEM_WEB_ASSETS_CPP} -DMANIFEST=${CMAKE_CURRENT_BINARY_DIR}/web_manifest.txt
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${pdsfem_web_depends} ${CMAKE_CURRENT_BINARY_DIR}/web_manifest.txt ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the dashboard's files"
  VERBATIM)

add_library(pdsfem_service STATIC)
target_include_directories(pdsfem_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_sources(pdsfem_service PRIVATE
  src/commands.cpp
  src/serve_command.cpp
  src/store/campaign_expansion.cpp
  src/store/change_feed.cpp
  src/store/job_key.cpp
  src/store/result_filter.cpp
  src/store/sqlite_db.cpp
  src/store/sqlite_store.cpp
  src/store/store_queries.cpp
  src/http/bearer_token.cpp
  src/http/http_api.cpp
  src/http/http_server.cpp
  src/http/job_artifacts.cpp
  src/http/origin_check.cpp
  src/http/request_limits.cpp
  src/http/request_text.cpp
  src/http/results_table.cpp
  src/http/web_assets.cpp
  ${PDSFEM_WEB_ASSETS_CPP}
  src/executors/child_process.cpp
  src/executors/command.cpp
  src/executors/job_runner.cpp
  src/executors/local_executor.cpp
  src/executors/progress_file.cpp
  src/executors/slurm_executor.cpp
  src/executors/slurm_state.cpp
  src/client/cancel_command.cpp
  src/client/http_client.cpp
  src/client/progress_bar.cpp
  src/client/results_command.cpp
  src/client/status_command.cpp
  src/client/submit_command.cpp
  src/client/validate_campaign_command.cpp)
target_link_libraries(pdsfem_service PUBLIC pdsfem_engine
  PRIVATE pdsfem_warnings pdsfem_fp SQLite::SQLite3 PkgConfig::HTTPLIB OpenSSL::SSL OpenSSL::Crypto Threads::Threads)
