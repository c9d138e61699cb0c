# C tests of the cipher library, one executable per concern, run by CTest
# (scripts/test.sh runs them under AddressSanitizer + UBSan).
foreach(t IN ITEMS keys ops malformed diagnose threads loading paillier keyfile fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.c)
    add_executable(test_cipher_${t} test_${t}.c)
    target_link_libraries(test_cipher_${t} PRIVATE cipher ${GMP_LIBRARY} Threads::Threads m)
    cipher_runpath(test_cipher_${t} "\$ORIGIN/${CIPHER_BIN_TO_LIB}")
    add_test(NAME cipher_${t} COMMAND test_cipher_${t})
    set_tests_properties(cipher_${t} PROPERTIES TIMEOUT 60
      ENVIRONMENT "ENCDYN_TEST_LIB_DIR=${CIPHER_LIB_DIR}")
  endif()
endforeach()

# The SEAL backends, when SEAL was built (scripts/build_seal.sh).
foreach(backend IN LISTS CIPHER_SEAL_BACKENDS)
  string(REPLACE "seal-" "" scheme ${backend})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_seal_${scheme}.c)
    add_executable(test_cipher_seal_${scheme} test_seal_${scheme}.c)
    target_link_libraries(test_cipher_seal_${scheme} PRIVATE cipher ${GMP_LIBRARY} m)
    cipher_runpath(test_cipher_seal_${scheme} "\$ORIGIN/${CIPHER_BIN_TO_LIB}")
    add_dependencies(test_cipher_seal_${scheme} cipher_${backend})
    add_test(NAME cipher_seal_${scheme} COMMAND test_cipher_seal_${scheme})
    set_tests_properties(cipher_seal_${scheme} PROPERTIES TIMEOUT 300)
  endif()
endforeach()

# The bundle: a copy of the lib directory works on its own.
add_executable(test_cipher_bundle test_bundle.c)
target_include_directories(test_cipher_bundle PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_link_libraries(test_cipher_bundle PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(test_cipher_bundle cipher)
add_test(NAME cipher_bundle
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bundle_test.sh ${CIPHER_LIB_DIR} $<TARGET_FILE:test_cipher_bundle>)
