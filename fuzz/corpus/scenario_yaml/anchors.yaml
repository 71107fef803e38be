duration_s: &d 1
reference: &r {type: line, speed_mps: 0.2}
metrics: {window_end_s: *d}
compare:
  - {name: x, reference: *r}
  - {name: y, plugins: [no_such_plugin.so]}
