# vantage_msgs: the project's own message types (idl/vantage_msgs/msg/*.idl).
set(vantage_msgs_msg)
