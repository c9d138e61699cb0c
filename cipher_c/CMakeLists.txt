# The cipher library: libcipher.so (the dispatcher behind cipher.h) and one
# shared library per backend, all in one directory next to copies of the GMP
# and libsodium shared libraries they need, each with RUNPATH $ORIGIN, so the
# directory works wherever it is copied (an FMU's binaries/linux64).
#
# Built from the top-level CMakeLists (add_subdirectory) or standalone:
#   cmake -S cipher_c -B build-x && cmake --build build-x && ctest --test-dir build-x
cmake_minimum_required(VERSION 3.20)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(EncDynCipher C)
  include(${CMAKE_CURRENT_SOURCE_DIR}/../cmake/encdyn_options.cmake)
endif()

set(CIPHER_LIB_DIR ${CMAKE_LIBRARY_OUTPUT_DIRECTORY})

find_path(GMP_INCLUDE_DIR gmp.h REQUIRED)
find_library(GMP_LIBRARY NAMES gmp REQUIRED)
find_path(SODIUM_INCLUDE_DIR sodium.h REQUIRED)
find_library(SODIUM_LIBRARY NAMES sodium REQUIRED)
find_package(Threads REQUIRED)

# Copy the real shared objects under their SONAME (libgmp.so.10, libsodium.so.23)
# into the library directory: the loader finds them there through $ORIGIN.
set(CIPHER_BUNDLED)
foreach(lib IN ITEMS ${GMP_LIBRARY} ${SODIUM_LIBRARY})
  get_filename_component(real ${lib} REALPATH)
  get_filename_component(realname ${real} NAME)
  string(REGEX REPLACE "^(lib[^.]+\\.so\\.[0-9]+).*$" "\\1" soname ${realname})
  if(NOT soname MATCHES "\\.so\\.[0-9]+$")
    message(FATAL_ERROR "cannot derive the SONAME of ${real}")
  endif()
  add_custom_command(
    OUTPUT ${CIPHER_LIB_DIR}/${soname}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CIPHER_LIB_DIR}
    COMMAND ${CMAKE_COMMAND} -E copy ${real} ${CIPHER_LIB_DIR}/${soname}
    DEPENDS ${real}
    COMMENT "Bundling ${soname} into ${CIPHER_LIB_DIR}")
  list(APPEND CIPHER_BUNDLED ${CIPHER_LIB_DIR}/${soname})
endforeach()
add_custom_target(cipher_bundle ALL DEPENDS ${CIPHER_BUNDLED})

# RUNPATH $ORIGIN for the libraries; executables (tests, benchmark) in bin/
# find them through $ORIGIN/../lib. The build tree uses the same runpath as
# an install, so what is tested is what ships.
function(cipher_runpath target origin)
  set_target_properties(${target} PROPERTIES
    BUILD_WITH_INSTALL_RPATH ON
    INSTALL_RPATH "${origin}"
    C_VISIBILITY_PRESET hidden)
  add_dependencies(${target} cipher_bundle)
endfunction()
file(RELATIVE_PATH CIPHER_BIN_TO_LIB ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CIPHER_LIB_DIR})

add_library(cipher SHARED src/cipher.c src/codec.c src/loader.c src/keyfile.c src/rng.c)
target_include_directories(cipher
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${GMP_INCLUDE_DIR}
  PRIVATE ${SODIUM_INCLUDE_DIR})
target_link_libraries(cipher PRIVATE ${GMP_LIBRARY} ${SODIUM_LIBRARY} ${CMAKE_DL_LIBS} m)
cipher_runpath(cipher "\$ORIGIN")

# Backends link GMP only; randomness comes from the dispatcher's services.
foreach(backend IN ITEMS plain dyer paillier)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/backends/${backend}.c)
    add_library(cipher_${backend} MODULE backends/${backend}.c)
    set_target_properties(cipher_${backend} PROPERTIES PREFIX "lib" SUFFIX ".so")
    target_include_directories(cipher_${backend} PRIVATE
      ${CMAKE_CURRENT_SOURCE_DIR}/include ${GMP_INCLUDE_DIR})
    target_link_libraries(cipher_${backend} PRIVATE ${GMP_LIBRARY})
    cipher_runpath(cipher_${backend} "\$ORIGIN")
    add_dependencies(cipher cipher_${backend})
  endif()
endforeach()

# The SEAL backends (seal-bfv, seal-ckks): C++ modules exporting the same C table, with
# Microsoft SEAL linked statically, so the directory still needs only GMP and libsodium.
# SEAL is built once into build/deps/seal by scripts/build_seal.sh (scripts/setup.sh runs it);
# every build tree (release, ASan) links that one build.
set(ENCDYN_SEAL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../build/deps/seal CACHE PATH
  "Microsoft SEAL 4.1 install prefix (scripts/build_seal.sh)")
find_package(SEAL 4.1 CONFIG QUIET PATHS ${ENCDYN_SEAL_DIR} NO_DEFAULT_PATH)
set(CIPHER_SEAL_BACKENDS)
if(SEAL_FOUND)
  enable_language(CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  foreach(scheme IN ITEMS bfv ckks)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/backends/seal_${scheme}.cpp)
      set(target cipher_seal-${scheme})
      add_library(${target} MODULE backends/seal_${scheme}.cpp)
      set_target_properties(${target} PROPERTIES PREFIX "lib" SUFFIX ".so"
        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
      target_include_directories(${target} PRIVATE
        ${CMAKE_CURRENT_SOURCE_DIR}/include ${GMP_INCLUDE_DIR})
      target_link_libraries(${target} PRIVATE SEAL::seal ${GMP_LIBRARY})
      if(NOT ENCDYN_SANITIZE)
        # an FMU carries no C++ runtime of its own build machine
        target_link_options(${target} PRIVATE -static-libstdc++ -static-libgcc)
      endif()
      cipher_runpath(${target} "\$ORIGIN")
      add_dependencies(cipher ${target})
      list(APPEND CIPHER_SEAL_BACKENDS seal-${scheme})
    endif()
  endforeach()
else()
  message(STATUS "Microsoft SEAL not found in ${ENCDYN_SEAL_DIR}: seal-bfv and seal-ckks are "
    "not built (scripts/setup.sh builds SEAL)")
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()

set(CIPHER_BENCH ${CMAKE_CURRENT_SOURCE_DIR}/../benchmarks/bench_cipher.c)
if(EXISTS ${CIPHER_BENCH})
  add_executable(bench_cipher ${CIPHER_BENCH})
  target_link_libraries(bench_cipher PRIVATE cipher ${GMP_LIBRARY} m)
  cipher_runpath(bench_cipher "\$ORIGIN/${CIPHER_BIN_TO_LIB}")
endif()
set(SEAL_BENCH ${CMAKE_CURRENT_SOURCE_DIR}/../benchmarks/bench_seal.cpp)
if(SEAL_FOUND AND EXISTS ${SEAL_BENCH})
  # the SEAL backends beside SEAL called directly (benchmarks/bench_cipher.py runs it)
  add_executable(bench_seal ${SEAL_BENCH})
  target_include_directories(bench_seal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${GMP_INCLUDE_DIR})
  target_link_libraries(bench_seal PRIVATE cipher SEAL::seal ${GMP_LIBRARY})
  cipher_runpath(bench_seal "\$ORIGIN/${CIPHER_BIN_TO_LIB}")
  add_dependencies(bench_seal cipher_seal-bfv cipher_seal-ckks)
endif()
