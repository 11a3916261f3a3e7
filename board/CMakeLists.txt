# Boards (DESIGN.md §3): one folder per board, built only when cross-compiling. A board folder
# holds startup, vector table, clocks, pin map and which driver serves what, and links the
# firmware image.
add_subdirectory(joint_ctrl_f405)
