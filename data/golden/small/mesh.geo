// Written by dvib-mesh from scenario 'small'. Mesh with:
//   gmsh -2 THIS.geo -format msh41 -o mesh.msh
SetFactory("OpenCASCADE");
General.NumThreads = 1; // one thread: the same mesh on every run
Mesh.Algorithm = 6; // Frontal-Delaunay: well-shaped triangles
Mesh.MeshSizeFromPoints = 1;
Mesh.MeshSizeFromCurvature = 0;
Mesh.MeshSizeExtendFromBoundary = 1;
Geometry.Tolerance = 1e-12;

// body 0: target
pts[] = {};
p = newp; Point(p) = {0.0, 0.0, 0, 0.004};
pts[] += p;
p = newp; Point(p) = {0.02, 0.0, 0, 0.004};
pts[] += p;
p = newp; Point(p) = {0.02, 0.02, 0, 0.004};
pts[] += p;
p = newp; Point(p) = {0.0, 0.02, 0, 0.004};
pts[] += p;
ls[] = {};
l = newl; Line(l) = {pts[0], pts[1]}; ls[] += l;
l = newl; Line(l) = {pts[1], pts[2]}; ls[] += l;
l = newl; Line(l) = {pts[2], pts[3]}; ls[] += l;
l = newl; Line(l) = {pts[3], pts[0]}; ls[] += l;
cl = newll; Curve Loop(cl) = ls[];
s = news; Plane Surface(s) = {cl};
body0[] = {s};
MeshSize{ PointsOf{ Surface{body0[]}; } } = 0.004;
Physical Surface("target", 1) = {body0[]};

// body 1: flyer
pts[] = {};
p = newp; Point(p) = {0.005, 0.0225, 0, 0.004};
pts[] += p;
p = newp; Point(p) = {0.015, 0.0225, 0, 0.004};
pts[] += p;
p = newp; Point(p) = {0.015, 0.0265, 0, 0.004};
pts[] += p;
p = newp; Point(p) = {0.005, 0.0265, 0, 0.004};
pts[] += p;
ls[] = {};
l = newl; Line(l) = {pts[0], pts[1]}; ls[] += l;
l = newl; Line(l) = {pts[1], pts[2]}; ls[] += l;
l = newl; Line(l) = {pts[2], pts[3]}; ls[] += l;
l = newl; Line(l) = {pts[3], pts[0]}; ls[] += l;
cl = newll; Curve Loop(cl) = ls[];
s = news; Plane Surface(s) = {cl};
body1[] = {s};
MeshSize{ PointsOf{ Surface{body1[]}; } } = 0.004;
Physical Surface("flyer", 2) = {body1[]};
