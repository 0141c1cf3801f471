# What the fuzz targets check of one input (checks.*): linked by the libFuzzer entry points
# below and by the test that replays the saved crash inputs (tests/fuzz).
slamlab_library(fuzz_checks SOURCES checks.cpp
                PUBLIC_DEPS slamlab::scenario slamlab::replay slamlab::results)

if(SLAMLAB_FUZZ)
  set(fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                 -fno-omit-frame-pointer)
  # The code the inputs go through: the readers, what they write back with, and the checks.
  foreach(lib io record scenario results replay fuzz_checks)
    target_compile_options(slamlab_${lib} PRIVATE ${fuzz_flags})
  endforeach()
  # The seed corpora, written from the tree by scripts/fuzz.sh.
  add_executable(slamlab_fuzz_seeds make_seeds.cpp)
  target_link_libraries(slamlab_fuzz_seeds PRIVATE slamlab::fuzz_checks slamlab::sim)
  target_link_options(slamlab_fuzz_seeds PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  slamlab_target_defaults(slamlab_fuzz_seeds)
  foreach(target scenario run_record slamlab_log mrclam)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_compile_options(fuzz_${target} PRIVATE ${fuzz_flags})
    target_link_libraries(fuzz_${target} PRIVATE slamlab::fuzz_checks)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    slamlab_target_defaults(fuzz_${target})
  endforeach()
endif()
