# The documentation held against the code: scenario keys and values, methods, and the
# include layering of the module folders (docs_test.cpp says what each test checks).
amm_test(docs_test SOURCES docs_test.cpp LIBS amm::config)
