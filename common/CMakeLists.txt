# Header-only math shared by firmware and host (Eigen fixed-size + the standard library only).
add_library(plantar_common INTERFACE)
add_library(plantar::common ALIAS plantar_common)
target_include_directories(plantar_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(plantar_common INTERFACE Eigen3::Eigen)
target_compile_features(plantar_common INTERFACE cxx_std_20)
