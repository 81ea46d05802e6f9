# Project-wide warning and sanitizer flags, applied through an interface target so that
# third-party headers (included as SYSTEM) stay quiet.
add_library(grains_warnings INTERFACE)
target_compile_options(grains_warnings INTERFACE -Wall -Wextra -Wpedantic)
# No -march=native: Debian's PCL/Eigen objects are built without it, and mixed Eigen
# alignment between our code and theirs crashes at run time.

if(GRAINS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GRAINS_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(GRAINS_FUZZ)
  # libFuzzer targets (fuzz/, `make fuzz`, clang only): every translation unit carries the
  # coverage instrumentation the fuzzer steers by, and AddressSanitizer turns a silent
  # overrun into a reported crash.
  add_compile_options(-fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address)
endif()
