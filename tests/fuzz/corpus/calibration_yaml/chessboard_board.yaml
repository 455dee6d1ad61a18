board: chessboard
cols: 9
rows: 6
square: 0.025
