# vantage_msgs: the project's own interfaces (idl/vantage_msgs/{msg,srv}/*.idl).
set(vantage_msgs_msg AngleGridTile AngleGrid Panorama ObjectInView ObjectsInView Collision
  GoalCandidate ExplorationDecision PanoramaStatus NavigationStatus ExplorationStatus FusedObject FusedObjects
  CompressedPanorama)
set(vantage_msgs_srv CapturePanorama SaveMap NavigateTo CancelNavigation)
