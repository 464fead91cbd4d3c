// An open trench beside the track: a case the structured generator cannot build.
// Two layers (interface at z = -3 m) under a flat free surface; the trench, 1 m wide and
// 4 m deep (through the top layer, 1 m into the bottom one), runs 10 m along the track at
// 6 <= y <= 7 m, -5 <= x <= 5 m. Its walls and floor are traction-free. Half model in y
// (the track centre line y = 0 is a symmetry plane).
//   -8 <= x <= 8 m, 0 <= y <= 16 m, -8 <= z <= 0 m; elements of at most 1 m.
// Built as a tiling of boxes (the trench's boxes left out) fused conformally with
// BooleanFragments, then every curve transfinite by its length, every surface recombined
// and every volume transfinite: all hexahedra.
// Physical volumes: top_layer, bottom_layer. Physical surfaces: track (loaded strip
// 0 <= y <= 1.5 m at z = 0), free_surface (rest of the ground, trench walls and floor),
// symmetry (y = 0), absorbing (x = -8, x = 8, y = 16, z = -8).
// Make: gmsh -3 -format msh41 trench.geo -o trench.msh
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
      // Leave out the trench: middle x span, y in [6, 7], z in [-4, 0].
      If (!(i == 1 && j == 2 && k >= 1))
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
// Conformal: shared faces merged, tags of the boxes kept (no box is cut by another).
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
trench[] = Surface In BoundingBox {-Tx - e, Ty0 - e, -Td - e, Tx + e, Ty1 + e, e};
Physical Surface("free_surface") = {ground[], trench[]};
Physical Surface("symmetry") = {Surface In BoundingBox {-8 - e, -e, -8 - e, 8 + e, e, e}};
Physical Surface("absorbing") = {Surface In BoundingBox {-8 - e, -e, -8 - e, -8 + e, 16 + e, e},
                                 Surface In BoundingBox {8 - e, -e, -8 - e, 8 + e, 16 + e, e},
                                 Surface In BoundingBox {-8 - e, 16 - e, -8 - e, 8 + e, 16 + e, e},
                                 Surface In BoundingBox {-8 - e, -e, -8 - e, 8 + e, 16 + e, -8 + e}};
Mesh.MshFileVersion = 4.1;
