# One per-peer signal reading as a robot's WiFi reports it: `robot` heard `peer` at
# header.stamp with rssi_dbm at its receiver (commap-rssi's line, on ROS). The positions come
# from the two robots' pose topics at that stamp (commap-bag import; ros/README.md, "Bags").
Header header
uint16 robot       # the receiving robot (the reading's destination and taker)
uint16 peer        # the transmitting robot (the reading's source)
float64 rssi_dbm   # dBm at the receiver, -120..0
