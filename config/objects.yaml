# The synthetic camera's object catalogue (include/neurodyn/sim/catalogue.h).
# name: unique; shape: box | cylinder | bottle | mug | ball | cone
# size [m]: box [x, y, z]; cylinder, bottle, mug, cone [diameter, height]; ball [diameter]
# colour, colour2: RGB 0..255 (base and pattern); pattern: plain | label | stripes | checks | dots | text
# text: printed on the surface (default: the name); rest: upright | side (lying, long axis along x)
# symmetry: the shape's turn symmetry on the table (n: alike every 360/n deg, 0: any angle, 1: none);
#   default from the shape: ball, upright can/bottle/cone 0; box 2 (4 with equal horizontal sides);
#   lying can 2; lying bottle or cone, mug, mesh 1
# The name "hand" is reserved for the distractor.
objects:
  - {name: cereal_box,   shape: box,      size: [0.19, 0.06, 0.27], colour: [230, 190, 30],  colour2: [200, 30, 30],  pattern: label,   text: "CORN", rest: side}
  - {name: tea_box,      shape: box,      size: [0.07, 0.07, 0.15], colour: [40, 120, 60],   colour2: [240, 230, 200], pattern: text,   text: "TEA", rest: side}
  - {name: tissue_box,   shape: box,      size: [0.12, 0.11, 0.24], colour: [120, 170, 230], colour2: [255, 255, 255], pattern: dots,   rest: side}
  - {name: book_red,     shape: box,      size: [0.15, 0.03, 0.22], colour: [170, 25, 35],   colour2: [240, 210, 120], pattern: text,   text: "NOVEL", rest: side}
  - {name: book_blue,    shape: box,      size: [0.13, 0.025, 0.19], colour: [30, 50, 140],  colour2: [250, 250, 250], pattern: label,  text: "ATLAS", rest: side}
  - {name: chess_box,    shape: box,      size: [0.16, 0.05, 0.16], colour: [20, 20, 20],    colour2: [235, 235, 235], pattern: checks, rest: side}
  - {name: soap_bar,     shape: box,      size: [0.06, 0.03, 0.10], colour: [240, 180, 200], colour2: [150, 60, 110],  pattern: text,   text: "SOAP", rest: side}
  - {name: juice_carton, shape: box,      size: [0.07, 0.07, 0.20], colour: [250, 130, 20], colour2: [60, 140, 40],   pattern: stripes, text: "JUICE", rest: side}
  - {name: pizza_box,    shape: box,      size: [0.22, 0.04, 0.22], colour: [200, 160, 110], colour2: [180, 30, 20],  pattern: label,  text: "PIZZA", rest: side}
  - {name: dice_block,   shape: box,      size: [0.08, 0.08, 0.08], colour: [250, 250, 245], colour2: [30, 30, 30],   pattern: dots,   rest: upright}
  - {name: cola_can,     shape: cylinder, size: [0.066, 0.12], colour: [200, 20, 25],  colour2: [250, 250, 250], pattern: label,   text: "COLA", rest: side}
  - {name: lemon_can,    shape: cylinder, size: [0.066, 0.12], colour: [230, 230, 60], colour2: [40, 140, 50],   pattern: stripes, text: "LEMON", rest: side}
  - {name: tuna_can,     shape: cylinder, size: [0.085, 0.045], colour: [40, 90, 170], colour2: [250, 250, 250], pattern: label,  text: "TUNA", rest: upright}
  - {name: soup_can,     shape: cylinder, size: [0.075, 0.10], colour: [250, 250, 250], colour2: [200, 30, 40],  pattern: label,  text: "SOUP", rest: side}
  - {name: coffee_tin,   shape: cylinder, size: [0.10, 0.15], colour: [90, 55, 30],   colour2: [230, 190, 120], pattern: text,   text: "COFFEE", rest: side}
  - {name: chips_tube,   shape: cylinder, size: [0.075, 0.24], colour: [30, 150, 60], colour2: [250, 220, 50],  pattern: label,   text: "CHIPS", rest: side}
  - {name: candle,       shape: cylinder, size: [0.06, 0.14], colour: [240, 235, 210], colour2: [150, 40, 160], pattern: stripes, rest: side}
  - {name: water_bottle, shape: bottle,   size: [0.07, 0.22], colour: [120, 190, 230], colour2: [30, 60, 160], pattern: label,   text: "AQUA", rest: side}
  - {name: wine_bottle,  shape: bottle,   size: [0.075, 0.30], colour: [40, 90, 40],   colour2: [230, 215, 170], pattern: label,  text: "VINO", rest: side}
  - {name: ketchup,      shape: bottle,   size: [0.065, 0.20], colour: [190, 20, 20],  colour2: [250, 250, 250], pattern: text,   text: "KETCHUP", rest: side}
  - {name: shampoo,      shape: bottle,   size: [0.06, 0.19], colour: [150, 90, 200],  colour2: [255, 240, 120], pattern: dots,   rest: side}
  - {name: milk_bottle,  shape: bottle,   size: [0.08, 0.24], colour: [245, 245, 245], colour2: [40, 110, 200], pattern: checks, rest: side}
  - {name: red_mug,      shape: mug,      size: [0.08, 0.095], colour: [200, 40, 40],  colour2: [250, 250, 250], pattern: dots,    rest: upright}
  - {name: blue_mug,     shape: mug,      size: [0.085, 0.10], colour: [40, 80, 190],  colour2: [250, 220, 60],  pattern: stripes, rest: upright}
  - {name: white_mug,    shape: mug,      size: [0.08, 0.09], colour: [240, 240, 235], colour2: [20, 20, 20],    pattern: text,    text: "BOSS", rest: upright}
  - {name: tennis_ball,  shape: ball,     size: [0.067], colour: [200, 230, 40],  colour2: [250, 250, 250], pattern: stripes}
  - {name: soccer_ball,  shape: ball,     size: [0.14],  colour: [245, 245, 245], colour2: [25, 25, 25],    pattern: checks}
  - {name: orange,       shape: ball,     size: [0.08],  colour: [245, 140, 20],  colour2: [220, 110, 10],  pattern: dots}
  - {name: traffic_cone, shape: cone,     size: [0.10, 0.18], colour: [250, 100, 20], colour2: [250, 250, 250], pattern: stripes, rest: side}
  - {name: party_hat,    shape: cone,     size: [0.09, 0.14], colour: [160, 40, 180], colour2: [250, 220, 40],  pattern: dots,    rest: side}
  - {name: glue_stick,   shape: cylinder, size: [0.03, 0.11], colour: [250, 200, 30], colour2: [30, 30, 150],   pattern: label,   text: "GLUE", rest: side}
  - {name: sponge,       shape: box,      size: [0.07, 0.04, 0.11], colour: [250, 230, 80], colour2: [40, 160, 70], pattern: checks, rest: side}
