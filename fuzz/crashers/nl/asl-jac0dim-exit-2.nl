g3 0 1 0	# problem rosenbr2
 2 0 1 0 0	# vars, constraiobjectives, ranges, eqns
 0 1	# nonlinear constraints, objectives
 0 0	# network constraints: nonlinear, linear
 0 2 0	# nonlinear vars in constraints, objectives, both
 0 0 0 1	# linear network variables; functions; arith, flags
 0 0 0 0 0	# discrete variables: binary, integer, nolinear (b,c,o)
 0 2	# nonzeros in Jacobian, gradients
 0 0	# max name lengths: constraints, variables
 0 0 0 0 0	# common exprs: b,c,o,c1,o1
O0 0
o0
o2
n100
o5
o1
v1
o5
v0
n2
n2
o5
o0
n-1
v0
n2
x2
0 -1.2
1 1
b
3
3
k1
0
G0 2
0 0
1 0
