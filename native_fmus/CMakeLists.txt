# Native Co-Simulation FMUs: one folder per model (model.json + model.c) over
# the shared framework and its family's code (families/<family>/, named in
# model.json's sources), each built twice from the same source: FMI 2.0 into
# build/native_fmus/<Model>/ and FMI 3.0 (the same core under fmi3.c, its fmi2*
# symbols hidden) into build/native_fmus_fmi3/<Model>/. The generator writes each
# modelDescription.xml and C variable table from model.json next to the binary
# <Model>.so; scripts/export_native.sh packages them (<Model>.fmu, <Model>_fmi3.fmu).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(ENCDYN_GEN ${CMAKE_CURRENT_SOURCE_DIR}/tools/gen_model.py)
set(ENCDYN_FW ${CMAKE_CURRENT_SOURCE_DIR}/framework)

file(GLOB model_jsons CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/model.json)
foreach(json IN LISTS model_jsons)
  get_filename_component(dir ${json} DIRECTORY)
  get_filename_component(name ${dir} NAME)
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
  foreach(fmi IN ITEMS 2 3)
    if(fmi EQUAL 2)
      set(target ${name})
      set(out ${CMAKE_BINARY_DIR}/native_fmus/${name})
      set(gen_flag "")
      set(layer "")
    else()
      set(target ${name}_fmi3)
      set(out ${CMAKE_BINARY_DIR}/native_fmus_fmi3/${name})
      set(gen_flag --fmi3)
      set(layer ${ENCDYN_FW}/fmi3.c)
    endif()
    add_custom_command(
      OUTPUT ${out}/modelDescription.xml ${out}/${name}_vars.h ${out}/index.html
      COMMAND Python3::Interpreter ${ENCDYN_GEN} build ${json} ${out} ${gen_flag}
      DEPENDS ${json} ${ENCDYN_GEN}
      COMMENT "Generating the FMI ${fmi}.0 model description of ${name}")
    add_library(${target} MODULE ${dir}/model.c ${ENCDYN_FW}/fmu.c ${layer} ${out}/${name}_vars.h)
    if(NOT no_sources)
      string(JSON n LENGTH ${sources})
      math(EXPR last "${n} - 1")
      foreach(i RANGE ${last})
        string(JSON src GET ${sources} ${i})
        if(src MATCHES "/")  # a model family's file, relative to native_fmus/ (families/<family>/)
          get_filename_component(family ${CMAKE_CURRENT_SOURCE_DIR}/${src} DIRECTORY)
          target_sources(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${src})
          target_include_directories(${target} PRIVATE ${family})
        else()  # a file of the framework
          target_sources(${target} PRIVATE ${ENCDYN_FW}/${src})
        endif()
      endforeach()
    endif()
    if(fmi EQUAL 3)
      target_compile_definitions(${target} PRIVATE FMI2_EXPORT=)
    endif()
    target_include_directories(${target} PRIVATE ${ENCDYN_FW} ${out})
    target_link_libraries(${target} PRIVATE m)
    if(encrypted)
      target_link_libraries(${target} PRIVATE cipher ${CMAKE_DL_LIBS})
    endif()
    set_target_properties(${target} PROPERTIES
      OUTPUT_NAME ${name}
      PREFIX ""
      LIBRARY_OUTPUT_DIRECTORY ${out}
      C_VISIBILITY_PRESET hidden
      # In the FMU, libcipher.so and its backends sit next to the model binary.
      BUILD_WITH_INSTALL_RPATH ON
      INSTALL_RPATH "$ORIGIN")
  endforeach()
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
# Each life cycle runs on both binaries of a model (FMI 2.0 and its FMI 3.0 twin);
# the failing allocator needs FMI 2.0's allocateMemory callback, and the FMI 3.0
# layer allocates nothing the core does not.
foreach(name IN LISTS ENCDYN_KEY_HOLDERS)
  foreach(target IN ITEMS ${name} ${name}_fmi3)
    add_test(NAME fmu_cycles_${target} COMMAND fmu_driver $<TARGET_FILE:${target}> - --cycles 3 --steps 0)
  endforeach()
  add_test(NAME fmu_fail_alloc_${name} COMMAND fmu_driver $<TARGET_FILE:${name}> - --fail-alloc 12 --steps 0)
  set_tests_properties(fmu_cycles_${name} fmu_cycles_${name}_fmi3 fmu_fail_alloc_${name} PROPERTIES
    ENVIRONMENT "LD_LIBRARY_PATH=${CMAKE_LIBRARY_OUTPUT_DIRECTORY}")
endforeach()
foreach(name IN LISTS ENCDYN_EVALUATORS)
  string(REGEX MATCH "^[A-Z][a-z]+" system ${name})
  string(TOLOWER ${system} system)
  set(public --string publicFile=${CMAKE_SOURCE_DIR}/examples/keys/${system}_split.pub)
  foreach(target IN ITEMS ${name} ${name}_fmi3)
    add_test(NAME fmu_cycles_${target}
             COMMAND fmu_driver $<TARGET_FILE:${target}> - ${public} --cycles 3 --steps 100 --h 0.004)
  endforeach()
  add_test(NAME fmu_fail_alloc_${name}
           COMMAND fmu_driver $<TARGET_FILE:${name}> - ${public} --fail-alloc 12 --steps 2 --h 0.004)
  set_tests_properties(fmu_cycles_${name} fmu_cycles_${name}_fmi3 fmu_fail_alloc_${name} PROPERTIES
    ENVIRONMENT "LD_LIBRARY_PATH=${CMAKE_LIBRARY_OUTPUT_DIRECTORY}")
endforeach()
foreach(name IN LISTS ENCDYN_FMUS)
  foreach(target IN ITEMS ${name} ${name}_fmi3)
    add_test(NAME fmu_cycles_${target}
             COMMAND fmu_driver $<TARGET_FILE:${target}> - --cycles 3 --steps 100 --h 0.02)
  endforeach()
  # Each of the first 12 allocations failing in turn: a clean NULL or error, never a crash.
  add_test(NAME fmu_fail_alloc_${name}
           COMMAND fmu_driver $<TARGET_FILE:${name}> - --fail-alloc 12 --steps 2 --h 0.02)
  set_tests_properties(fmu_cycles_${name} fmu_cycles_${name}_fmi3 fmu_fail_alloc_${name} PROPERTIES
    ENVIRONMENT "LD_LIBRARY_PATH=${CMAKE_LIBRARY_OUTPUT_DIRECTORY}")
endforeach()
