# One reading of the communication map, whole: what commap's readings CSV holds in a row
# (x_src,y_src,x_dst,y_dst,rssi_dbm,robot,seq). header.frame_id is the map frame; header.stamp
# when it was taken (or its place in the mission when that is unknown).
Header header
uint16 robot       # the robot that took it (the receiver); with seq the reading's id
uint32 seq
float64 x_src      # metres, map frame: the transmitter
float64 y_src
float64 x_dst      # the receiver
float64 y_dst
float64 rssi_dbm   # dBm at the receiver, -120..0
