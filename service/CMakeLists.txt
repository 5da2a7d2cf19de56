# The job daemon and its HTTP clients: `pdsfem serve|submit|status|results|cancel`.
add_library(pdsfem_service STATIC)
target_include_directories(pdsfem_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_sources(pdsfem_service PRIVATE
  src/bearer_token.cpp
  src/campaign_expansion.cpp
  src/cancel_command.cpp
  src/child_process.cpp
  src/commands.cpp
  src/http_api.cpp
  src/http_server.cpp
  src/http_client.cpp
  src/job_artifacts.cpp
  src/job_key.cpp
  src/local_executor.cpp
  src/progress_bar.cpp
  src/request_limits.cpp
  src/request_text.cpp
  src/result_filter.cpp
  src/results_command.cpp
  src/results_table.cpp
  src/serve_command.cpp
  src/sqlite_db.cpp
  src/sqlite_store.cpp
  src/status_command.cpp
  src/store_queries.cpp
  src/submit_command.cpp
  src/validate_campaign_command.cpp)
target_link_libraries(pdsfem_service PUBLIC pdsfem_engine
  PRIVATE pdsfem_warnings pdsfem_fp SQLite::SQLite3 PkgConfig::HTTPLIB OpenSSL::SSL OpenSSL::Crypto Threads::Threads)
