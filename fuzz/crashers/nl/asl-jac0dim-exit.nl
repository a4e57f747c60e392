g3 1 1 0	# problem hs034
 3 2 1 0 0	# vars, constraints, objectives, ranges, eqns
 2 0	# nonlinear constraints, objectives
 0 0	# network constraints: nonlinear, linear
 2 0 0	# nonlinear vars in constraints, objectives, both
 0 0 0 1	# linear network variables; functions; arith, flags
 0 0 0 0 0	# discrete variables: binary, integer, nonlinear (b,c,o) 
4 1	# nonzeros in Jacobian, gradients
 0 0	# max nAAAAame lengths: constraints, variables
 0 0 0 0 0	# common exprs: b,c,o,c1,o1
C0
o16
o44
v0
C1
o16
o44
v1
O0 0
n0
x3
0 0
1 1.05
2 2.9
r
2 0
2 0
b
0 0 100
0 0 100
0 0 10
k2
1
3
J0 2
0 0
1 1
J1 2
1 0
2 1
G0 1
0 -1
