"""Full-order gait optimization (FROST's job, without MATLAB): direct collocation in CasADi + IPOPT.

    python -m mtc_codegen.gaitopt optimize --terrain flat --speed 0.5 --guess T.json -o OUT.json

Run by `mtc gait optimize`. Modules:
- `robot`: the control model of `mtc_codegen.model` seen as the optimizer needs it (contact points in
  the terrain frame, spring closures, mirror map for relabeling, limits);
- `inverse_dynamics`: D qdd + C qd + G by Newton-Euler (no mass matrix), for the NLP's dynamics;
- `problem`: the NLP (one right-stance domain, rigid impact, relabeling to left stance), with its
  Jacobian and Hessian assembled per stage;
- `guess`: the default initial guess, by inverse kinematics of a template gait;
- `export`: gait library (mtc-gait/1 JSON), FROST .mat, plot.
"""
