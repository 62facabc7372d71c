# The fuzz targets are built by run_fuzz.sh with clang++ -fsanitize=fuzzer (independent of the
# project's compiler); CTest's short run of all of them (fuzz.all_short) is registered in
# tests/can/CMakeLists.txt. docs/fuzzing.md lists the targets and their executions.
