# tools/check-docs.py: README.md and docs/ against the repository and the built binary.
find_package(Python3 COMPONENTS Interpreter REQUIRED)

add_test(NAME tools.check_docs
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check-docs.py
                 --root ${PROJECT_SOURCE_DIR} --pointguard $<TARGET_FILE:pointguard>
                 --exclude ${PROJECT_BINARY_DIR})
add_test(NAME tools.check_docs_names_every_planted_mistake
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_docs_test.py
                 ${PROJECT_SOURCE_DIR}/tools/check-docs.py $<TARGET_FILE:pointguard>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data)
set_tests_properties(tools.check_docs tools.check_docs_names_every_planted_mistake
                     PROPERTIES ENVIRONMENT "${POINTGUARD_TEST_ENV}" LABELS docs)
