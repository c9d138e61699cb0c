cmake_minimum_required(VERSION 3.20)
project(EncDyn C)

include(cmake/encdyn_options.cmake)
add_subdirectory(cipher_c)
add_subdirectory(native_fmus)
