# tests of this folder are added by flowarrest_test(); see ../CMakeLists.txt
flowarrest_test(box_test unit box_test.cpp)
flowarrest_test(neighbor_list_test unit neighbor_list_test.cpp)
flowarrest_test(lammps_data_test unit lammps_data_test.cpp)
flowarrest_test(initial_state_test unit initial_state_test.cpp)
flowarrest_test(contact_history_test unit contact_history_test.cpp)
flowarrest_test(pair_forces_test unit pair_forces_test.cpp)
flowarrest_test(candidate_gap_test unit candidate_gap_test.cpp)
