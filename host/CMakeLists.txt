# Host-side libraries (Linux).
add_subdirectory(can)
