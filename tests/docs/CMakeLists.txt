# The documentation held against the code: scenario keys and values and the methods
# (scenarios_doc_test.cpp), the include layering of the module folders (layering_test.cpp);
# each file's header says what its tests check.
amm_test(docs_test SOURCES scenarios_doc_test.cpp layering_test.cpp LIBS amm::config)
