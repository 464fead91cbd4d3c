// Watermael site: the track embankment on two soil layers whose interface dips at
// 18 degrees; a cross-section in the (y, z) plane extruded along the track (x).
// Half model in y: the track centre line y = 0 is a symmetry plane. Assumed geometry (the
// paper does not give it): embankment 1 m high, crest half-width 2 m, side slope 1:1.5 (toe
// at y = 3.5 m); interface 2 m below the free field under the track, dipping away from the
// track at 18 degrees (z = -2 - y tan 18deg: 8.50 m deep at y = 20 m); bottom at z = -12 m.
//   -8 <= x <= 8 m, 0 <= y <= 20 m; elements 1 m along the track, 0.5-1.5 m across.
// Physical volumes: embankment, top_layer, bottom_layer (the scenario's material names).
// Physical surfaces: track (crest strip 0 <= y <= 1.25 m under the sleepers: loaded),
// free_surface (rest of the crest, slope, ground), symmetry (y = 0),
// absorbing (x = -8, x = 8, y = 20, z = -12).
// Make: gmsh -3 -format msh41 watermael_embankment.geo -o watermael_embankment.msh
He = 1.0; Bs = 1.25; Bc = 2.0; Bt = 3.5;  // height; sleeper strip, crest and toe half-widths
Y = 20.0; Zb = -12.0; X0 = -8.0; Lx = 16.0; h = 1.0;
d0 = 2.0; t = Tan(18 * Pi / 180);
// Columns: [0, Bs] (2 elements), [Bs, Bt] (3), [Bt, Y] (11). Layers: bottom 4, top 5, embankment 2.
yc[] = {0, Bs, Bt, Y}; nc[] = {2, 3, 11};
yt[] = {0, Bs, Bc};  // column edges on the crest (the last one on the slope's top)

For i In {0:3}
  Point(1 + i) = {X0, yc[i], Zb};              // bottom
  Point(5 + i) = {X0, yc[i], -d0 - yc[i] * t};  // interface
  Point(9 + i) = {X0, yc[i], 0};               // ground level
EndFor
For i In {0:2}
  Point(13 + i) = {X0, yt[i], He};             // crest
EndFor
// Horizontal lines: level k (0 bottom, 1 interface, 2 ground), column i: 10 k + i + 1.
For k In {0:2}
  For i In {0:2}
    Line(10 * k + i + 1) = {4 * k + i + 1, 4 * k + i + 2};
    Transfinite Curve{10 * k + i + 1} = nc[i] + 1;
  EndFor
EndFor
For i In {0:1}
  Line(31 + i) = {13 + i, 14 + i};
  Transfinite Curve{31 + i} = nc[i] + 1;
EndFor
// Vertical lines: layer k (0 bottom, 1 top, 2 embankment), edge i: 100 + 10 k + i.
nl[] = {4, 5, 2};
For k In {0:1}
  For i In {0:3}
    Line(100 + 10 * k + i) = {4 * k + i + 1, 4 * k + i + 5};
    Transfinite Curve{100 + 10 * k + i} = nl[k] + 1;
  EndFor
EndFor
For i In {0:2}
  Line(120 + i) = {9 + i, 13 + i};
  Transfinite Curve{120 + i} = nl[2] + 1;
EndFor
// Quadrangles, transfinite and recombined.
For k In {0:2}
  For i In {0:2}
    If (k < 2 || i < 2)
      top = (k < 2) ? 10 * (k + 1) + i + 1 : 31 + i;
      Curve Loop(10 * k + i + 1) = {10 * k + i + 1, 100 + 10 * k + i + 1, -top, -(100 + 10 * k + i)};
      Plane Surface(10 * k + i + 1) = {10 * k + i + 1};
      Transfinite Surface{10 * k + i + 1};
      Recombine Surface{10 * k + i + 1};
    EndIf
  EndFor
EndFor
bottom[] = {1, 2, 3}; top[] = {11, 12, 13}; emb[] = {21, 22};
vb[] = {}; vt[] = {}; ve[] = {};
For i In {0:2}
  out[] = Extrude {Lx, 0, 0} { Surface{bottom[i]}; Layers{Lx / h}; Recombine; };
  vb[] += out[1];
  out[] = Extrude {Lx, 0, 0} { Surface{top[i]}; Layers{Lx / h}; Recombine; };
  vt[] += out[1];
EndFor
For i In {0:1}
  out[] = Extrude {Lx, 0, 0} { Surface{emb[i]}; Layers{Lx / h}; Recombine; };
  ve[] += out[1];
EndFor

e = 1e-6; X1 = X0 + Lx;
Physical Volume("embankment") = {ve[]};
Physical Volume("top_layer") = {vt[]};
Physical Volume("bottom_layer") = {vb[]};
Physical Surface("track") = {Surface In BoundingBox {X0 - e, -e, He - e, X1 + e, Bs + e, He + e}};
Physical Surface("free_surface") = {Surface In BoundingBox {X0 - e, Bs - e, He - e, X1 + e, Bc + e, He + e},
                                    Surface In BoundingBox {X0 - e, Bc - e, -e, X1 + e, Bt + e, He + e},
                                    Surface In BoundingBox {X0 - e, Bt - e, -e, X1 + e, Y + e, e}};
Physical Surface("symmetry") = {Surface In BoundingBox {X0 - e, -e, Zb - e, X1 + e, e, He + e}};
Physical Surface("absorbing") = {Surface In BoundingBox {X0 - e, -e, Zb - e, X0 + e, Y + e, He + e},
                                 Surface In BoundingBox {X1 - e, -e, Zb - e, X1 + e, Y + e, He + e},
                                 Surface In BoundingBox {X0 - e, Y - e, Zb - e, X1 + e, Y + e, He + e},
                                 Surface In BoundingBox {X0 - e, -e, Zb - e, X1 + e, Y + e, Zb + e}};
Mesh.MshFileVersion = 4.1;
