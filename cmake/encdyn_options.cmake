# Compiler settings shared by the top-level build and a standalone cipher_c build:
# C11, position-independent code, warnings as errors, optional ASan+UBSan, and every
# shared library in <build>/lib so backends sit next to libcipher.so.
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-Wall -Wextra -Werror)

option(ENCDYN_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
if(ENCDYN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
enable_testing()
