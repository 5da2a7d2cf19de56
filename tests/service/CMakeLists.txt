# Service tests: campaign expansion, the SQLite store, result filters and the executor as gtest
# binaries; the schema agreement and the daemon end to end (real daemon, real HTTP client on
# loopback) as Python scripts run by /usr/bin/python3.
set(PDSFEM_SERVICE_PY /usr/bin/python3)

add_test(NAME service.campaign_schema_agreement
         COMMAND ${PDSFEM_SERVICE_PY} ${CMAKE_CURRENT_SOURCE_DIR}/campaign_schema_agreement_test.py
                 $<TARGET_FILE:pdsfem> ${PROJECT_SOURCE_DIR})
set_tests_properties(service.campaign_schema_agreement PROPERTIES TIMEOUT 120)

# pdsfem_service_test(NAME sources...): a gtest binary that sees the service's private headers.
function(pdsfem_service_test name)
  pdsfem_add_test(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/service/src)
  target_link_libraries(${name} PRIVATE pdsfem_service)
endfunction()

pdsfem_service_test(test_campaign_expansion campaign_expansion_test.cpp)
pdsfem_service_test(test_sqlite_store sqlite_store_test.cpp)
pdsfem_service_test(test_slurm_state slurm_state_test.cpp)
pdsfem_service_test(test_slurm_script slurm_script_test.cpp)

# The test fixture that imitates `pdsfem run` for the executor's crash and cancel tests.
add_executable(fake_engine fake_engine.cpp)
target_link_libraries(fake_engine PRIVATE pdsfem_warnings nlohmann_json::nlohmann_json)

add_test(NAME service.daemon_e2e
         COMMAND ${PDSFEM_SERVICE_PY} ${CMAKE_CURRENT_SOURCE_DIR}/daemon_e2e_test.py
                 $<TARGET_FILE:pdsfem> $<TARGET_FILE:fake_engine> ${PROJECT_SOURCE_DIR})
set_tests_properties(service.daemon_e2e PROPERTIES TIMEOUT 900)

# Issue 13: a bad-request corpus, slow and bursting clients, damaged databases, one daemon a folder
# and a port, planted links, ranges, cancel-and-resubmit and keep-alive latency.
add_test(NAME service.daemon_hardening
         COMMAND ${PDSFEM_SERVICE_PY} ${CMAKE_CURRENT_SOURCE_DIR}/daemon_hardening_test.py
                 $<TARGET_FILE:pdsfem> $<TARGET_FILE:fake_engine> ${PROJECT_SOURCE_DIR})
set_tests_properties(service.daemon_hardening PROPERTIES TIMEOUT 300)

# Issue 14: result.json and the progress lines against schemas/result.schema.json and
# schemas/progress.schema.json, on real runs (fracture-free, cracking and resumed, pictures deferred).
add_test(NAME service.result_schemas
         COMMAND ${PDSFEM_SERVICE_PY} ${CMAKE_CURRENT_SOURCE_DIR}/result_schemas_test.py $<TARGET_FILE:pdsfem>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(service.result_schemas PROPERTIES TIMEOUT 300)

# Issue 15's metrics: /metrics accepted by a real Prometheus (promtool check metrics, Debian's
# prometheus package, installed by the test where missing; exit 77, a skip, where it cannot be).
add_test(NAME service.metrics_promtool
         COMMAND ${PDSFEM_SERVICE_PY} ${CMAKE_CURRENT_SOURCE_DIR}/metrics_promtool_test.py $<TARGET_FILE:pdsfem>
                 $<TARGET_FILE:fake_engine>)
set_tests_properties(service.metrics_promtool PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)

# The daemon running each job over 2 MPI ranks (--ranks-per-job; built with -DPDSFEM_MPI=ON).
if(PDSFEM_MPI)
  add_test(NAME service.daemon_mpi
           COMMAND ${PDSFEM_SERVICE_PY} ${CMAKE_CURRENT_SOURCE_DIR}/daemon_mpi_test.py $<TARGET_FILE:pdsfem>
                   $<TARGET_FILE:pdsfem-mpi> ${PROJECT_SOURCE_DIR})
  set_tests_properties(service.daemon_mpi PROPERTIES TIMEOUT 600 PROCESSORS 2)  # two ranks: run alone
endif()
