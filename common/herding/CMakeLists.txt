# herding_control: the paper's fields and controllers, one agent at a time.
add_library(herding_control STATIC
  blending.cpp
  obstacle_model.cpp
  formation_field.cpp
  attacker_controller.cpp
  arc_formation.cpp
  finite_time_control.cpp
  defender_controller.cpp
)
target_link_libraries(herding_control PUBLIC herding_math PRIVATE herding_warnings)
