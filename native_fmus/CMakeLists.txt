# Native FMI 2.0 Co-Simulation FMUs: one folder per model (model.json + model.c)
# over the shared framework. The generator writes each modelDescription.xml and
# the C variable table from model.json into build/native_fmus/<Model>/, next to
# the FMU binary <Model>.so; scripts/export_native.sh packages them.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(ENCDYN_GEN ${CMAKE_CURRENT_SOURCE_DIR}/tools/gen_model.py)
set(ENCDYN_FW ${CMAKE_CURRENT_SOURCE_DIR}/framework)

file(GLOB model_jsons CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/model.json)
foreach(json IN LISTS model_jsons)
  get_filename_component(dir ${json} DIRECTORY)
  get_filename_component(name ${dir} NAME)
  set(out ${CMAKE_BINARY_DIR}/native_fmus/${name})
  file(READ ${json} description)
  string(JSON encrypted ERROR_VARIABLE no_cipher GET ${description} cipher)
  if(no_cipher)
    # an evaluator of the split has no cipher parameters, but links the library
    string(JSON encrypted ERROR_VARIABLE no_cipher GET ${description} split)
  endif()
  string(JSON sources ERROR_VARIABLE no_sources GET ${description} sources)
  if(no_cipher)
    set(encrypted "")
  endif()
  if(encrypted AND NOT TARGET cipher)
    message(WARNING "native_fmus: no cipher target, skipping the encrypted FMU ${name}")
    continue()
  endif()
  add_custom_command(
    OUTPUT ${out}/modelDescription.xml ${out}/${name}_vars.h ${out}/index.html
    COMMAND Python3::Interpreter ${ENCDYN_GEN} build ${json} ${out}
    DEPENDS ${json} ${ENCDYN_GEN}
    COMMENT "Generating the model description of ${name}")
  add_library(${name} MODULE ${dir}/model.c ${ENCDYN_FW}/fmu.c ${out}/${name}_vars.h)
  if(NOT no_sources)
    string(JSON n LENGTH ${sources})
    math(EXPR last "${n} - 1")
    foreach(i RANGE ${last})
      string(JSON src GET ${sources} ${i})
      target_sources(${name} PRIVATE ${ENCDYN_FW}/${src})
    endforeach()
  endif()
  target_include_directories(${name} PRIVATE ${ENCDYN_FW} ${out})
  target_link_libraries(${name} PRIVATE m)
  if(encrypted)
    target_link_libraries(${name} PRIVATE cipher ${CMAKE_DL_LIBS})
  endif()
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    LIBRARY_OUTPUT_DIRECTORY ${out}
    C_VISIBILITY_PRESET hidden
    # In the FMU, libcipher.so and its backends sit next to the model binary.
    BUILD_WITH_INSTALL_RPATH ON
    INSTALL_RPATH "$ORIGIN")
  string(JSON split ERROR_VARIABLE no_split GET ${description} split)
  if(no_split)
    list(APPEND ENCDYN_FMUS ${name})
  elseif(split STREQUAL "evaluator")
    list(APPEND ENCDYN_EVALUATORS ${name})
  else()
    list(APPEND ENCDYN_KEY_HOLDERS ${name})
  endif()
endforeach()

# A C loop driver over one extracted FMU binary: benchmarks and leak checks.
add_executable(fmu_driver ${CMAKE_CURRENT_SOURCE_DIR}/bench/fmu_driver.c)
target_include_directories(fmu_driver PRIVATE ${ENCDYN_FW})
target_link_libraries(fmu_driver PRIVATE ${CMAKE_DL_LIBS} m)

# Life cycles and steps of every FMU binary from the build tree, so that CI
# runs the framework and models under AddressSanitizer and UBSan too. A
# split-key FMU needs its peer's ciphertexts to compute: a key holder runs its
# life cycle (the key derived from its seed) without a step; an evaluator, with
# the example's public file, steps on inputs nobody has set yet (all-zero
# wires, which it skips). tests/test_fmu_split.py drives both with their peers.
foreach(name IN LISTS ENCDYN_KEY_HOLDERS)
  add_test(NAME fmu_cycles_${name} COMMAND fmu_driver $<TARGET_FILE:${name}> - --cycles 3 --steps 0)
  add_test(NAME fmu_fail_alloc_${name} COMMAND fmu_driver $<TARGET_FILE:${name}> - --fail-alloc 12 --steps 0)
  set_tests_properties(fmu_cycles_${name} fmu_fail_alloc_${name} PROPERTIES
    ENVIRONMENT "LD_LIBRARY_PATH=${CMAKE_LIBRARY_OUTPUT_DIRECTORY}")
endforeach()
foreach(name IN LISTS ENCDYN_EVALUATORS)
  string(REGEX MATCH "^[A-Z][a-z]+" system ${name})
  string(TOLOWER ${system} system)
  set(public --string publicFile=${CMAKE_SOURCE_DIR}/examples/keys/${system}_split.pub)
  add_test(NAME fmu_cycles_${name}
           COMMAND fmu_driver $<TARGET_FILE:${name}> - ${public} --cycles 3 --steps 100 --h 0.004)
  add_test(NAME fmu_fail_alloc_${name}
           COMMAND fmu_driver $<TARGET_FILE:${name}> - ${public} --fail-alloc 12 --steps 2 --h 0.004)
  set_tests_properties(fmu_cycles_${name} fmu_fail_alloc_${name} PROPERTIES
    ENVIRONMENT "LD_LIBRARY_PATH=${CMAKE_LIBRARY_OUTPUT_DIRECTORY}")
endforeach()
foreach(name IN LISTS ENCDYN_FMUS)
  add_test(NAME fmu_cycles_${name}
           COMMAND fmu_driver $<TARGET_FILE:${name}> - --cycles 3 --steps 100 --h 0.02)
  # Each of the first 12 allocations failing in turn: a clean NULL or error, never a crash.
  add_test(NAME fmu_fail_alloc_${name}
           COMMAND fmu_driver $<TARGET_FILE:${name}> - --fail-alloc 12 --steps 2 --h 0.02)
  set_tests_properties(fmu_cycles_${name} fmu_fail_alloc_${name} PROPERTIES
    ENVIRONMENT "LD_LIBRARY_PATH=${CMAKE_LIBRARY_OUTPUT_DIRECTORY}")
endforeach()
