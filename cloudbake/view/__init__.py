"""`cloudbake view`: a bake in a three.js page, served locally (README, "Looking at a bake").

bake_folder reads and checks what a bake folder holds; server serves it with the page
(static/, plain ES modules and GLSL) and the pinned three.js; browser drives headless Chromium
for screenshots, the tests and the frame-rate benchmark; app holds the two entry points
(serve, screenshot) the CLI calls.
"""
