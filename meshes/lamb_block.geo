// Lamb's problem, quarter model: a uniform half-space block of 1 m cubes.
//   0 <= x <= 12 m, 0 <= y <= 12 m, -8 <= z <= 0 m; 12 x 12 x 8 = 1152 hexahedra.
// Symmetry planes x = 0 and y = 0 (the point load sits at the origin on both), free surface
// z = 0, absorbing dashpots on x = 12, y = 12 and z = -8. It coincides node for node with the
// structured generator's uniform box of the same size and spacing.
// Make: gmsh -3 -format msh41 lamb_block.geo -o lamb_block.msh
h = 1.0;  // element edge (m)
Lx = 12.0; Ly = 12.0; H = 8.0;

Point(1) = {0, 0, -H};
l[] = Extrude {Lx, 0, 0} { Point{1}; Layers{Lx / h}; };
s[] = Extrude {0, Ly, 0} { Curve{l[1]}; Layers{Ly / h}; Recombine; };
v[] = Extrude {0, 0, H} { Surface{s[1]}; Layers{H / h}; Recombine; };

e = 1e-6;
Physical Volume("halfspace") = {v[1]};
Physical Surface("free_surface") = {Surface In BoundingBox {-e, -e, -e, Lx + e, Ly + e, e}};
Physical Surface("symmetry") = {Surface In BoundingBox {-e, -e, -H - e, e, Ly + e, e},
                                Surface In BoundingBox {-e, -e, -H - e, Lx + e, e, e}};
Physical Surface("absorbing") = {Surface In BoundingBox {Lx - e, -e, -H - e, Lx + e, Ly + e, e},
                                 Surface In BoundingBox {-e, Ly - e, -H - e, Lx + e, Ly + e, e},
                                 Surface In BoundingBox {-e, -e, -H - e, Lx + e, Ly + e, -H + e}};
Mesh.MshFileVersion = 4.1;
