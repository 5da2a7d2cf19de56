# The job daemon and its HTTP clients: `pdsfem serve|submit|status|results|cancel`. One folder a
# role: store/ (SQLite, campaigns, jobs), http/ (the API and its server), executors/ (where runs
# run), client/ (the commands that talk to a daemon).
add_library(pdsfem_service STATIC)
target_include_directories(pdsfem_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_sources(pdsfem_service PRIVATE
  src/commands.cpp
  src/serve_command.cpp
  src/store/campaign_expansion.cpp
  src/store/job_key.cpp
  src/store/result_filter.cpp
  src/store/sqlite_db.cpp
  src/store/sqlite_store.cpp
  src/store/store_queries.cpp
  src/http/bearer_token.cpp
  src/http/http_api.cpp
  src/http/http_server.cpp
  src/http/job_artifacts.cpp
  src/http/request_limits.cpp
  src/http/request_text.cpp
  src/http/results_table.cpp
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
