# herding_math: vectors, angles, super-ellipses, the blending function, the neighbour grid, the
# assignment problem.
add_library(herding_math STATIC
  angles.cpp
  super_ellipse.cpp
  blending.cpp
  neighbour_grid.cpp
  min_cost_assignment.cpp
)
target_include_directories(herding_math PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(herding_math PUBLIC cxx_std_17)
target_link_libraries(herding_math PUBLIC Eigen3::Eigen PRIVATE herding_warnings)
