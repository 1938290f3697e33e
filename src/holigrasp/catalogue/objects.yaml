# holigrasp object catalogue.
#
# Every category names a shape template (src/holigrasp/catalogue/shapes.py), the ranges its
# shape parameters are sampled from (a two-number list [low, high] is sampled uniformly, in
# metres; anything else is fixed), its parts with a material and a colour palette, the rest
# poses it is captured in with their probabilities, how many instances the default dataset
# holds, and its binary labels for the 23 affordances of thesis Table 0.9.
#
# Labels follow the thesis's reading of the affordances: "Putting" is putting something into
# or onto the object, "Pounding" is being usable to pound with, "Shaking" is that shaking it
# does something useful (its content moves or comes out).

colours:
  white: [236, 236, 230]
  cream: [240, 228, 200]
  black: [30, 30, 32]
  grey: [128, 130, 134]
  silver: [192, 196, 200]
  steel: [160, 164, 170]
  brass: [190, 160, 90]
  red: [200, 40, 40]
  dark_red: [130, 20, 30]
  orange: [235, 130, 40]
  yellow: [240, 205, 50]
  lime: [150, 200, 60]
  green: [50, 150, 70]
  dark_green: [30, 90, 50]
  teal: [40, 140, 150]
  light_blue: [120, 180, 230]
  blue: [40, 80, 190]
  navy: [30, 40, 90]
  purple: [120, 60, 150]
  pink: [235, 140, 170]
  brown: [120, 80, 45]
  light_wood: [200, 160, 110]
  dark_wood: [110, 70, 40]
  kraft: [180, 140, 95]
  clear: [215, 230, 235]
  green_glass: [90, 140, 90]
  amber_glass: [150, 95, 40]

materials:
  # texture: procedural texture family (src/holigrasp/catalogue/textures.py)
  glass: {texture: glass}
  carton: {texture: print}
  porcelain: {texture: glaze}
  metal: {texture: brushed}
  plastic: {texture: speckle}
  wood: {texture: grain}

surfaces:
  # the support the object stands on: a base colour and a texture family
  oak_table: {colour: light_wood, texture: grain}
  dark_table: {colour: dark_wood, texture: grain}
  grey_laminate: {colour: grey, texture: speckle}
  white_counter: {colour: white, texture: speckle}
  checked_cloth: {colour: light_blue, texture: checker}
  green_mat: {colour: dark_green, texture: speckle}

categories:
  cup:
    template: vessel
    instances: 1
    poses: {upright: 0.8, side: 0.2}
    shape: {radius_bottom: [0.028, 0.034], radius_top: [0.036, 0.044], height: [0.08, 0.10], wall: 0.004}
    parts:
      body: {material: [porcelain, plastic], palette: [white, cream, red, blue, yellow, green]}
    affordances: [Containing, Drinking, Pouring, Putting, Stacking, Rolling]

  paper_cup:
    template: vessel
    instances: 1
    poses: {upright: 0.7, side: 0.3}
    shape: {radius_bottom: [0.025, 0.03], radius_top: [0.038, 0.045], height: [0.085, 0.11], wall: 0.002}
    parts:
      body: {material: carton, palette: [white, kraft, red]}
    affordances: [Containing, Drinking, Pouring, Putting, Squeezing, Stacking]

  mug:
    template: vessel
    instances: 2
    poses: {upright: 0.8, side: 0.2}
    shape: {radius_bottom: [0.036, 0.044], radius_top: [0.036, 0.046], height: [0.085, 0.11], wall: 0.005,
            handle: loop, handle_radius: [0.005, 0.007], handle_size: [0.045, 0.06]}
    parts:
      body: {material: porcelain, palette: [white, black, red, blue, yellow, teal]}
      handle: {material: porcelain, colour: body}
    affordances: [Containing, Drinking, Handle Grasp, Hanging, Loop Grasp, Pouring, Putting]

  metal_mug:
    template: vessel
    instances: 1
    poses: {upright: 0.8, side: 0.2}
    shape: {radius_bottom: [0.038, 0.042], radius_top: [0.04, 0.044], height: [0.08, 0.1], wall: 0.002,
            handle: loop, handle_radius: 0.005, handle_size: [0.045, 0.055]}
    parts:
      body: {material: metal, palette: [steel, silver]}
      handle: {material: metal, colour: body}
    affordances: [Containing, Drinking, Handle Grasp, Hanging, Loop Grasp, Pouring, Putting, Pounding]

  drinking_glass:
    template: vessel
    instances: 1
    poses: {upright: 0.8, side: 0.2}
    shape: {radius_bottom: [0.026, 0.032], radius_top: [0.032, 0.04], height: [0.09, 0.13], wall: 0.003}
    parts:
      body: {material: glass, palette: [clear, clear, green_glass]}
    affordances: [Containing, Drinking, Pouring, Putting, Rolling]

  bowl:
    template: vessel
    instances: 2
    poses: {upright: 1.0}
    shape: {radius_bottom: [0.035, 0.05], radius_top: [0.07, 0.09], height: [0.05, 0.07], wall: 0.005}
    parts:
      body: {material: [porcelain, plastic], palette: [white, cream, blue, green, orange]}
    affordances: [Containing, Eating From, Pouring, Putting, Stacking]

  plate:
    template: vessel
    instances: 1
    poses: {upright: 1.0}
    shape: {radius_bottom: [0.06, 0.07], radius_top: [0.1, 0.12], height: [0.015, 0.022], wall: 0.005}
    parts:
      body: {material: porcelain, palette: [white, cream, light_blue]}
    affordances: [Eating From, Putting, Stacking]

  frying_pan:
    template: vessel
    instances: 1
    poses: {upright: 1.0}
    shape: {radius_bottom: [0.08, 0.09], radius_top: [0.1, 0.11], height: [0.035, 0.045], wall: 0.004,
            handle: stick, handle_radius: [0.01, 0.012], handle_size: [0.15, 0.18]}
    parts:
      body: {material: metal, palette: [black, steel]}
      handle: {material: plastic, palette: [black, brown]}
    affordances: [Containing, Handle Grasp, Hanging, Pounding, Putting, Pouring, Tool]

  pot:
    template: vessel
    instances: 1
    poses: {upright: 1.0}
    shape: {radius_bottom: [0.075, 0.085], radius_top: [0.075, 0.085], height: [0.09, 0.11], wall: 0.003,
            handle: pair, handle_radius: 0.005, handle_size: 0.02, lid: true, lid_height: 0.01}
    parts:
      body: {material: metal, palette: [steel, silver]}
      handle: {material: metal, colour: body}
      lid: {material: [metal, glass], palette: [silver, clear]}
    affordances: [Containing, Handle Grasp, Lifting Top, Opening, Pouring, Putting, Loop Grasp]

  teapot:
    template: vessel
    instances: 1
    poses: {upright: 1.0}
    shape: {radius_bottom: [0.05, 0.06], radius_top: [0.045, 0.055], height: [0.1, 0.12], wall: 0.005,
            handle: loop, handle_radius: 0.007, handle_size: [0.06, 0.07], lid: true, lid_height: 0.012,
            spout: true, spout_length: [0.06, 0.08]}
    parts:
      body: {material: porcelain, palette: [white, cream, blue, dark_red]}
      handle: {material: porcelain, colour: body}
      spout: {material: porcelain, colour: body}
      lid: {material: porcelain, colour: body}
    affordances: [Containing, Handle Grasp, Lifting Top, Loop Grasp, Opening, Pouring]

  pitcher:
    template: vessel
    instances: 1
    poses: {upright: 1.0}
    shape: {radius_bottom: [0.045, 0.055], radius_top: [0.05, 0.06], height: [0.16, 0.2], wall: 0.004,
            handle: loop, handle_radius: 0.008, handle_size: [0.08, 0.1]}
    parts:
      body: {material: [plastic, glass], palette: [clear, light_blue, white]}
      handle: {material: plastic, colour: body}
    affordances: [Containing, Handle Grasp, Loop Grasp, Pouring, Putting]

  jar:
    template: vessel
    instances: 2
    poses: {upright: 0.7, side: 0.3}
    shape: {radius_bottom: [0.032, 0.042], radius_top: [0.032, 0.042], height: [0.08, 0.12], wall: 0.004,
            lid: true, lid_height: [0.012, 0.016]}
    parts:
      body: {material: glass, palette: [clear]}
      lid: {material: metal, palette: [silver, red, yellow, green]}
    affordances: [Containing, Lifting Top, Opening, Pouring, Rolling, Shaking, Putting]

  bucket:
    template: vessel
    instances: 1
    poses: {upright: 1.0}
    shape: {radius_bottom: [0.08, 0.09], radius_top: [0.1, 0.11], height: [0.16, 0.19], wall: 0.003,
            handle: bail, handle_radius: 0.003}
    parts:
      body: {material: plastic, palette: [red, blue, yellow, green]}
      handle: {material: metal, palette: [silver]}
    affordances: [Containing, Hanging, Loop Grasp, Pouring, Putting]

  soda_can:
    template: bottle
    instances: 1
    poses: {upright: 0.6, side: 0.4}
    shape: {radius: 0.033, body_height: [0.105, 0.11], shoulder_height: 0.01, neck_radius: 0.027,
            neck_height: 0.002, cap_height: 0.001, taper: 0.06}
    parts:
      body: {material: metal, palette: [red, silver, blue, green, yellow]}
      cap: {material: metal, palette: [silver]}
    affordances: [Containing, Drinking, Opening, Pouring, Rolling, Shaking, Pounding, Stacking]

  food_can:
    template: bottle
    instances: 1
    poses: {upright: 0.6, side: 0.4}
    shape: {radius: [0.036, 0.042], body_height: [0.09, 0.11], shoulder_height: 0.002, neck_radius: 0.035,
            neck_height: 0.002, cap_height: 0.002}
    parts:
      body: {material: [metal, carton], palette: [silver, red, green, white]}
      cap: {material: metal, palette: [silver]}
    affordances: [Containing, Opening, Rolling, Pounding, Shaking, Stacking]

  water_bottle:
    template: bottle
    instances: 2
    poses: {upright: 0.6, side: 0.4}
    shape: {radius: [0.03, 0.038], body_height: [0.14, 0.19], shoulder_height: [0.03, 0.04], neck_radius: 0.013,
            neck_height: 0.015, cap_height: 0.014, head: cap}
    parts:
      body: {material: plastic, palette: [clear, light_blue]}
      cap: {material: plastic, palette: [blue, white, green, red]}
    affordances: [Containing, Drinking, Opening, Pouring, Rolling, Shaking, Squeezing, Pounding]

  glass_bottle:
    template: bottle
    instances: 2
    poses: {upright: 0.6, side: 0.4}
    shape: {radius: [0.03, 0.037], body_height: [0.16, 0.2], shoulder_height: [0.04, 0.06], neck_radius: 0.013,
            neck_height: [0.05, 0.07], cap_height: 0.012, head: cap}
    parts:
      body: {material: glass, palette: [green_glass, amber_glass, clear]}
      cap: {material: metal, palette: [brass, silver, red]}
    affordances: [Containing, Opening, Pouring, Rolling, Shaking, Pounding, Lifting Top]

  spray_bottle:
    template: bottle
    instances: 1
    poses: {upright: 1.0}
    shape: {radius: [0.035, 0.042], body_height: [0.13, 0.16], shoulder_height: 0.02, neck_radius: 0.014,
            neck_height: 0.02, cap_height: [0.05, 0.06], head: trigger}
    parts:
      body: {material: plastic, palette: [white, light_blue, clear]}
      head: {material: plastic, palette: [white, blue, orange]}
    affordances: [Containing, Spraying, Shaking, Squeezing, Opening, Pouring, Lifting Top]

  cleaning_spray:
    template: bottle
    instances: 1
    poses: {upright: 1.0}
    # a real spray bottle is about 7 cm across: the thesis robot (and an 8 cm Panda hand) grasps its body
    shape: {radius: [0.034, 0.037], body_height: [0.16, 0.19], shoulder_height: 0.03, neck_radius: 0.016,
            neck_height: 0.02, cap_height: [0.055, 0.065], head: trigger, taper: 0.1}
    parts:
      body: {material: plastic, palette: [yellow, lime, pink]}
      head: {material: plastic, palette: [white, red, green]}
    affordances: [Containing, Spraying, Shaking, Squeezing]

  aerosol_can:
    template: bottle
    instances: 1
    poses: {upright: 0.7, side: 0.3}
    shape: {radius: [0.025, 0.03], body_height: [0.15, 0.18], shoulder_height: 0.015, neck_radius: 0.012,
            neck_height: 0.005, cap_height: 0.03, head: dome}
    parts:
      body: {material: metal, palette: [white, blue, black, silver]}
      cap: {material: plastic, palette: [white, black, red]}
    affordances: [Containing, Spraying, Shaking, Rolling, Lifting Top]

  flask:
    template: bottle
    instances: 1
    poses: {upright: 0.6, side: 0.4}
    shape: {radius: [0.035, 0.04], body_height: [0.2, 0.24], shoulder_height: 0.01, neck_radius: 0.03,
            neck_height: 0.02, cap_height: 0.06, head: cup}
    parts:
      body: {material: metal, palette: [steel, black, red]}
      cap: {material: plastic, palette: [black, grey]}
    affordances: [Containing, Lifting Top, Opening, Pouring, Rolling, Shaking, Pounding]

  squeeze_bottle:
    template: bottle
    instances: 2
    poses: {upright: 0.8, side: 0.2}
    shape: {radius: [0.03, 0.036], body_height: [0.12, 0.15], shoulder_height: 0.03, neck_radius: 0.012,
            neck_height: 0.01, cap_height: 0.025, head: flip}
    parts:
      body: {material: plastic, palette: [red, yellow, white]}
      cap: {material: plastic, palette: [white, red, yellow]}
    affordances: [Containing, Lifting Top, Opening, Pouring, Shaking, Squeezing, Squeezing Out]

  shampoo_bottle:
    template: bottle
    instances: 1
    poses: {upright: 0.8, side: 0.2}
    shape: {radius: [0.03, 0.035], body_height: [0.15, 0.18], shoulder_height: 0.02, neck_radius: 0.015,
            neck_height: 0.01, cap_height: 0.02, head: flip, taper: -0.1}
    parts:
      body: {material: plastic, palette: [purple, pink, teal, white]}
      cap: {material: plastic, palette: [white, black]}
    affordances: [Containing, Lifting Top, Opening, Pouring, Shaking, Squeezing, Squeezing Out]

  salt_shaker:
    template: bottle
    instances: 2
    poses: {upright: 0.8, side: 0.2}
    shape: {radius: [0.02, 0.026], body_height: [0.06, 0.08], shoulder_height: 0.005, neck_radius: 0.019,
            neck_height: 0.005, cap_height: 0.02, head: dome}
    parts:
      body: {material: glass, palette: [clear]}
      cap: {material: metal, palette: [silver]}
    affordances: [Containing, Lifting Top, Opening, Pouring, Rolling, Shaking]

  cuboid_shaker:
    template: cuboid
    instances: 1
    poses: {upright: 0.8, side: 0.2}
    shape: {width: [0.035, 0.045], depth: [0.035, 0.045], height: [0.07, 0.09], top: lid, top_height: 0.012}
    parts:
      body: {material: [glass, plastic], palette: [clear, white]}
      lid: {material: [metal, plastic], palette: [silver, red, black]}
    affordances: [Containing, Lifting Top, Opening, Pouring, Shaking, Stacking]

  cereal_box:
    template: cuboid
    instances: 2
    poses: {upright: 0.6, side: 0.4}
    shape: {width: [0.19, 0.26], depth: [0.06, 0.08], height: [0.26, 0.32]}
    parts:
      body: {material: carton, palette: [yellow, red, blue, orange, green]}
    affordances: [Containing, Lifting Top, Opening, Pouring, Shaking, Stacking]

  potato_box:
    template: cuboid
    instances: 1
    poses: {upright: 0.6, side: 0.4}
    shape: {width: [0.12, 0.15], depth: [0.04, 0.05], height: [0.16, 0.19]}
    parts:
      body: {material: carton, palette: [yellow, orange, green]}
    affordances: [Containing, Lifting Top, Opening, Pouring, Shaking, Squeezing, Stacking]

  milk_carton:
    template: cuboid
    instances: 2
    poses: {upright: 0.8, side: 0.2}
    shape: {width: [0.065, 0.075], depth: [0.065, 0.075], height: [0.17, 0.2], top: gable, top_height: 0.035,
            cap_radius: 0.012, cap_height: 0.015}
    parts:
      body: {material: carton, palette: [white, light_blue, red]}
      top: {material: carton, colour: body}
      cap: {material: plastic, palette: [blue, white, red]}
    affordances: [Containing, Opening, Pouring, Shaking, Squeezing, Lifting Top]

  juice_carton:
    template: cuboid
    instances: 1
    poses: {upright: 0.8, side: 0.2}
    shape: {width: [0.06, 0.07], depth: [0.04, 0.045], height: [0.12, 0.14], top: cap, cap_radius: 0.01,
            cap_height: 0.012}
    parts:
      body: {material: carton, palette: [orange, yellow, lime]}
      cap: {material: plastic, palette: [white, green]}
    affordances: [Containing, Opening, Pouring, Shaking, Squeezing, Squeezing Out, Lifting Top]

  cookie_tin:
    template: cuboid
    instances: 1
    poses: {upright: 1.0}
    shape: {width: [0.14, 0.18], depth: [0.1, 0.13], height: [0.06, 0.08], top: lid, top_height: 0.015}
    parts:
      body: {material: metal, palette: [red, blue, dark_green]}
      lid: {material: metal, colour: body}
    affordances: [Containing, Lifting Top, Opening, Shaking, Stacking, Putting]

  building_block:
    template: cuboid
    instances: 1
    poses: {upright: 1.0}
    shape: {width: [0.03, 0.06], depth: [0.03, 0.04], height: [0.03, 0.04]}
    parts:
      body: {material: [wood, plastic], palette: [red, yellow, blue, green, light_wood]}
    affordances: [Playing, Stacking, Pounding]

  sponge:
    template: cuboid
    instances: 1
    poses: {upright: 1.0}
    shape: {width: [0.09, 0.11], depth: [0.06, 0.07], height: [0.025, 0.03], top: lid, top_height: 0.008}
    parts:
      body: {material: plastic, palette: [yellow, pink, light_blue]}
      lid: {material: plastic, palette: [green, dark_green]}
    affordances: [Scraping, Squeezing]

  toothpaste_tube:
    template: tube
    instances: 2
    poses: {upright: 1.0}
    shape: {length: [0.13, 0.17], radius: [0.014, 0.018], flat_width: [0.045, 0.055], cap_radius: 0.01,
            cap_length: 0.015}
    parts:
      body: {material: plastic, palette: [white, red, blue]}
      cap: {material: plastic, palette: [white, red, blue]}
    affordances: [Opening, Squeezing, Squeezing Out]

  knife:
    template: utensil
    instances: 2
    poses: {upright: 1.0}
    shape: {kind: knife, handle_length: [0.09, 0.12], handle_width: [0.016, 0.022], handle_thickness: 0.012,
            head_length: [0.1, 0.14], head_width: [0.018, 0.028], head_depth: 0.002}
    parts:
      handle: {material: [wood, plastic], palette: [dark_wood, black, red]}
      blade: {material: metal, palette: [steel, silver]}
    affordances: [Cutting, Scraping, Stirring, Tool]

  spoon:
    template: utensil
    instances: 2
    poses: {upright: 1.0}
    shape: {kind: spoon, handle_length: [0.1, 0.13], handle_width: [0.01, 0.014], handle_thickness: 0.003,
            head_length: [0.05, 0.06], head_width: [0.032, 0.04], head_depth: 0.012}
    parts:
      handle: {material: metal, palette: [steel, silver]}
      head: {material: metal, colour: handle}
    affordances: [Eating From, Scraping, Stirring, Tool]

  wooden_spoon:
    template: utensil
    instances: 1
    poses: {upright: 1.0}
    shape: {kind: spoon, handle_length: [0.2, 0.25], handle_width: 0.016, handle_thickness: 0.008,
            head_length: [0.06, 0.07], head_width: [0.04, 0.045], head_depth: 0.012}
    parts:
      handle: {material: wood, palette: [light_wood]}
      head: {material: wood, colour: handle}
    affordances: [Pounding, Scraping, Stirring, Tool]

  fork:
    template: utensil
    instances: 1
    poses: {upright: 1.0}
    shape: {kind: fork, handle_length: [0.1, 0.12], handle_width: [0.012, 0.015], handle_thickness: 0.009,
            head_length: [0.05, 0.06], head_width: [0.022, 0.026], head_depth: 0.007}
    parts:
      handle: {material: [plastic, wood, metal], palette: [black, white, light_wood, steel]}
      head: {material: metal, palette: [steel, silver]}
    affordances: [Eating From, Stirring, Tool]

  spatula:
    template: utensil
    instances: 1
    poses: {upright: 1.0}
    shape: {kind: spatula, handle_length: [0.16, 0.2], handle_width: 0.02, handle_thickness: 0.01,
            head_length: [0.08, 0.1], head_width: [0.06, 0.08], head_depth: 0.004}
    parts:
      handle: {material: [wood, plastic], palette: [light_wood, black]}
      head: {material: [plastic, metal], palette: [black, red, steel]}
    affordances: [Scraping, Stirring, Tool, Hanging]

  ladle:
    template: utensil
    instances: 1
    poses: {upright: 1.0}
    shape: {kind: ladle, handle_length: [0.2, 0.24], handle_width: 0.018, handle_thickness: 0.005,
            head_length: [0.08, 0.09], head_width: [0.08, 0.09], head_depth: 0.04}
    parts:
      handle: {material: metal, palette: [steel]}
      head: {material: metal, colour: handle}
    affordances: [Containing, Hanging, Pouring, Stirring, Tool, Scraping]

  hammer:
    template: tool
    instances: 2
    poses: {upright: 1.0}
    shape: {kind: hammer, handle_length: [0.22, 0.28], handle_radius: [0.012, 0.015], head_length: [0.1, 0.12],
            head_width: 0.025, head_height: 0.025}
    parts:
      handle: {material: [wood, plastic], palette: [light_wood, black, red]}
      head: {material: metal, palette: [steel, black]}
    affordances: [Hammering, Handle Grasp, Hanging, Pounding, Tool]

  mallet:
    template: tool
    instances: 1
    poses: {upright: 1.0}
    shape: {kind: mallet, handle_length: [0.22, 0.26], handle_radius: 0.012, head_length: [0.1, 0.12],
            head_width: 0.06, head_height: [0.05, 0.06]}
    parts:
      handle: {material: wood, palette: [light_wood]}
      head: {material: [wood, plastic], palette: [light_wood, black]}
    affordances: [Hammering, Handle Grasp, Pounding, Tool]

  screwdriver:
    template: tool
    instances: 2
    poses: {upright: 1.0}
    shape: {kind: screwdriver, handle_length: [0.09, 0.11], handle_radius: [0.012, 0.015], head_length: [0.08, 0.12],
            head_width: 0.006, head_height: 0.006}
    parts:
      handle: {material: plastic, palette: [red, yellow, blue, black]}
      shaft: {material: metal, palette: [steel]}
    affordances: [Handle Grasp, Rolling, Scraping, Stirring, Tool]

  wrench:
    template: tool
    instances: 1
    poses: {upright: 1.0}
    shape: {kind: wrench, handle_length: [0.14, 0.18], handle_radius: 0.009, head_length: 0.03,
            head_width: [0.035, 0.04], head_height: 0.007}
    parts:
      handle: {material: metal, palette: [steel, silver]}
      head: {material: metal, colour: handle}
    affordances: [Hammering, Hanging, Loop Grasp, Pounding, Tool]

  brush:
    template: tool
    instances: 1
    poses: {upright: 1.0}
    shape: {kind: brush, handle_length: [0.16, 0.2], handle_radius: 0.012, head_length: [0.1, 0.12],
            head_width: 0.05, head_height: 0.03}
    parts:
      handle: {material: [wood, plastic], palette: [light_wood, blue, red]}
      bristles: {material: plastic, palette: [black, white, orange]}
    affordances: [Handle Grasp, Hanging, Scraping, Tool]

  tennis_ball:
    template: ball
    instances: 1
    poses: {upright: 1.0}
    shape: {radius: [0.032, 0.034]}
    parts:
      body: {material: plastic, palette: [lime, yellow]}
    affordances: [Playing, Rolling, Squeezing, Pounding]

  ball:
    template: ball
    instances: 2
    poses: {upright: 1.0}
    shape: {radius: [0.05, 0.1]}
    parts:
      body: {material: plastic, palette: [red, blue, white, orange, purple]}
    affordances: [Playing, Rolling, Squeezing, Pounding]

  rubber_duck:
    template: toy
    instances: 1
    poses: {upright: 0.8, side: 0.2}
    shape: {kind: duck, size: [0.08, 0.11]}
    parts:
      body: {material: plastic, palette: [yellow]}
      head: {material: plastic, colour: body}
      beak: {material: plastic, palette: [orange, red]}
    affordances: [Playing, Squeezing]

  toy_car:
    template: toy
    instances: 1
    poses: {upright: 1.0}
    shape: {kind: car, size: [0.1, 0.14]}
    parts:
      body: {material: [plastic, metal], palette: [red, blue, yellow, green]}
      cabin: {material: plastic, palette: [light_blue, black]}
      wheels: {material: plastic, palette: [black]}
    affordances: [Playing, Rolling, Pounding]

  coat_hanger:
    template: hook
    instances: 2
    poses: {upright: 1.0}
    shape: {kind: coat_hanger, width: [0.36, 0.42], height: [0.1, 0.13], wire_radius: [0.004, 0.008]}
    parts:
      hook: {material: metal, palette: [silver, steel]}
      bar: {material: [wood, plastic, metal], palette: [light_wood, black, white]}
    affordances: [Hanging, Loop Grasp]

  s_hook:
    template: hook
    instances: 1
    poses: {upright: 1.0}
    shape: {kind: s_hook, width: 0.05, height: [0.08, 0.1], wire_radius: [0.0045, 0.0055]}
    parts:
      hook: {material: metal, palette: [silver, black]}
    affordances: [Hanging, Loop Grasp]
