# The docs' examples run as written (label protocol: most talk to a simulated board over TCP
# loopback): every fenced block with `$ COMMAND` lines in README.md and docs/*.md is run on a fresh
# `comanip-sim serve` and its output compared with the doc's, token by token, or says in a comment
# why it cannot run (tests/docs/check_doc_examples.py).
file(GLOB doc_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
add_test(NAME doc_examples
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_examples.py ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work ${PROJECT_SOURCE_DIR}/README.md ${doc_files})
set_tests_properties(doc_examples PROPERTIES LABELS protocol TIMEOUT 600)
