"""What a run is given: recipe, scene and AbeSim files, validated with
`path:line` errors, and the scene's classification decided at load time."""
