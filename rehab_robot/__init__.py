"""rehab_robot: ROS 2 control stack for upper-limb rehabilitation robots."""
