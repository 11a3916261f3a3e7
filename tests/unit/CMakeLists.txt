# One folder per concept of firmware/.
add_subdirectory(math)
add_subdirectory(arm)
add_subdirectory(sensing)
add_subdirectory(control)
add_subdirectory(encoders)
add_subdirectory(law)
add_subdirectory(passivity)
add_subdirectory(drivers)
