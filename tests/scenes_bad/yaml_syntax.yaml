# expect: YAML syntax error
name: bad
obstacles: [ {name: table
