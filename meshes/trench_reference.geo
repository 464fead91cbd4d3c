// Reference for trench.geo: the same site, boxes and mesh without the trench cut, so the
// screening shows as the difference between the two runs (tests/gmsh_solver.rs, README).
// Two layers (interface at z = -3 m) under a flat free surface, half model in y.
//   -8 <= x <= 8 m, 0 <= y <= 16 m, -8 <= z <= 0 m; elements of at most 1 m.
// Built as a tiling of boxes fused conformally with BooleanFragments, then every curve
// transfinite by its length, every surface recombined and every volume transfinite.
// Physical volumes: top_layer, bottom_layer. Physical surfaces: track (loaded strip
// 0 <= y <= 1.5 m at z = 0), free_surface (rest of the ground), symmetry (y = 0),
// absorbing (x = -8, x = 8, y = 16, z = -8).
// Make: gmsh -3 -format msh41 trench_reference.geo -o trench_reference.msh
SetFactory("OpenCASCADE");
h = 1.0;
xs[] = {-8, -5, 5, 8};
ys[] = {0, 1.5, 6, 7, 16};
zs[] = {-8, -4, -3, 0};
Bs = 1.5; Ty0 = 6; Ty1 = 7; Tx = 5; Td = 4;

top[] = {}; bot[] = {};
For i In {0:2}
  For j In {0:3}
    For k In {0:2}
      // Every box, the trench's included.
      If (1)
        b = newv;
        Box(b) = {xs[i], ys[j], zs[k], xs[i + 1] - xs[i], ys[j + 1] - ys[j], zs[k + 1] - zs[k]};
        If (k == 2)
          top[] += b;
        Else
          bot[] += b;
        EndIf
      EndIf
    EndFor
  EndFor
EndFor
// Conformal: shared faces merged (the same tiling as trench.geo).
BooleanFragments{ Volume{top[], bot[]}; Delete; }{}

cs[] = Curve "*";
For n In {0:#cs[] - 1}
  c = cs[n];
  bb[] = BoundingBox Curve{c};
  len = Sqrt((bb[3] - bb[0])^2 + (bb[4] - bb[1])^2 + (bb[5] - bb[2])^2);
  Transfinite Curve{c} = Ceil(len / h - 1e-3) + 1;  // OCC bounding boxes carry a small tolerance
EndFor
Transfinite Surface{:};
Recombine Surface{:};
Transfinite Volume{:};

e = 1e-6;
Physical Volume("top_layer") = {Volume In BoundingBox {-8 - e, -e, -3 - e, 8 + e, 16 + e, e}};
Physical Volume("bottom_layer") = {Volume In BoundingBox {-8 - e, -e, -8 - e, 8 + e, 16 + e, -3 + e}};
Physical Surface("track") = {Surface In BoundingBox {-8 - e, -e, -e, 8 + e, Bs + e, e}};
ground[] = Surface In BoundingBox {-8 - e, Bs - e, -e, 8 + e, 16 + e, e};
Physical Surface("free_surface") = {ground[]};
Physical Surface("symmetry") = {Surface In BoundingBox {-8 - e, -e, -8 - e, 8 + e, e, e}};
Physical Surface("absorbing") = {Surface In BoundingBox {-8 - e, -e, -8 - e, -8 + e, 16 + e, e},
                                 Surface In BoundingBox {8 - e, -e, -8 - e, 8 + e, 16 + e, e},
                                 Surface In BoundingBox {-8 - e, 16 - e, -8 - e, 8 + e, 16 + e, e},
                                 Surface In BoundingBox {-8 - e, -e, -8 - e, 8 + e, 16 + e, -8 + e}};
Mesh.MshFileVersion = 4.1;
