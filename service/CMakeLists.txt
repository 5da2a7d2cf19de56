# The job daemon and its HTTP clients: `pdsfem serve|submit|status|results|cancel`.
add_library(pdsfem_service STATIC)
target_include_directories(pdsfem_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_sources(pdsfem_service PRIVATE
  src/commands.cpp
  src/campaign_expansion.cpp
  src/job_key.cpp
  src/result_filter.cpp
  src/sqlite_store.cpp
  src/store_queries.cpp
  src/sqlite_db.cpp
  src/validate_campaign_command.cpp)
target_link_libraries(pdsfem_service PUBLIC pdsfem_engine
  PRIVATE pdsfem_warnings pdsfem_fp SQLite::SQLite3 PkgConfig::HTTPLIB OpenSSL::SSL OpenSSL::Crypto Threads::Threads)
