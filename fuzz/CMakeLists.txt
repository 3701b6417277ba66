# libFuzzer targets, one file per parser: fuzz/<name>_fuzz.cc becomes the executable
# <name>_fuzz, seeded from fuzz/corpus/<name>/ (scripts/fuzz runs them). Adding a parser's target
# is adding its file here: every target links every library a parser lives in.
# Built by the `fuzz` preset (clang, -fsanitize=fuzzer,address,undefined); see docs/reliability.md.
set(BURROW_FUZZ_LIBS burrow::io burrow::recording burrow::sim burrow::map xxhash)

file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cc)
add_custom_target(fuzzers)
foreach(source ${fuzz_sources})
  get_filename_component(target ${source} NAME_WE)
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE ${BURROW_FUZZ_LIBS} burrow_warnings)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers ${target})
endforeach()

# Writes the seed corpora (small valid files made by burrow's own writers) into fuzz/corpus/.
add_executable(fuzz_seeds seeds/make_seeds.cc)
target_link_libraries(fuzz_seeds PRIVATE burrow::io burrow::map burrow_warnings)
