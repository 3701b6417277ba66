#burrow::explore : the paper's exploration module (mapping loop, frontier goals, A* per
#representative, T_exp) plus a global memory of frontiers and a route graph to return to them.
burrow_module(explore PUBLIC burrow::map burrow::mapping burrow::terrain burrow::sensor burrow::control)
target_include_directories(burrow_explore SYSTEM PRIVATE ${LEMON_INCLUDE_DIRS})
