# The sources stay as clang-format writes them (.clang-format: Google, 80
# columns); scripts/format rewrites them.
add_test(NAME Style.ClangFormat
  COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/format --check)
