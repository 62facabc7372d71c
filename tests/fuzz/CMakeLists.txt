# The fuzz targets are built by run_fuzz.sh with clang++ -fsanitize=fuzzer (independent of the
# project's compiler); CTest's short run is registered in tests/can/CMakeLists.txt.
