# Host-side libraries (Linux).
add_subdirectory(can)
add_subdirectory(flash)
add_subdirectory(softfoot)
